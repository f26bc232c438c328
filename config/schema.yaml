# Not the whole schema: the sections `physics` and `training` (with `training.algorithm` and
# the learners' settings, `training.sb3`) and `claims`, the solver's settings in
# `noise_optimum` and `$defs.algorithm` (the learners' names) are generated from the fields
# of sabp.params.PhysicsParams, TrainingParams and SB3Params, sabp.claims.ClaimSettings and
# sabp.noise_optimum.NoiseOptimumSettings, where each setting's description, bounds and
# choices are declared once, and from sabp.learners.LEARNERS (sabp.config.config_schema).
# `python -m sabp schema` prints the whole schema; the Snakefile validates every config
# against it.
$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Config of the sabp workflow (docs/workflow.md). Every object is closed
  (additionalProperties: false), so a misspelt key stops Snakemake before any job.
  omega is in units of pi; Pe values are numbers > 0 or the string "inf".

$defs:
  not_nan:
    # NaN fails every comparison, so it passes minimum/maximum tests (and `<= 0` checks in
    # code); it is the only number that passes both of these, which no other number can.
    not: {minimum: 1, maximum: 0}
  finite:
    description: a finite number (NaN and infinities are rejected)
    type: number
    $ref: "#/$defs/not_nan"
    minimum: -1.7976931348623157e+308
    maximum: 1.7976931348623157e+308
  nonnegative:
    $ref: "#/$defs/finite"
    minimum: 0
  positive:
    $ref: "#/$defs/finite"
    exclusiveMinimum: 0
  pe:
    description: a Peclet number > 0; inf (.inf or "inf") means no noise
    anyOf:
      - {type: number, exclusiveMinimum: 0, $ref: "#/$defs/not_nan"}
      - {type: string, enum: ["inf"]}
  pe_list:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/pe"}
  radius_list:
    type: array
    minItems: 1
    items: {$ref: "#/$defs/positive"}
  grid:
    type: object
    additionalProperties: false
    required: [omega, pe_train, pe_sim, a_p, seeds]
    properties:
      omega:
        description: barrier angular velocities in units of pi (1 = pi)
        type: array
        minItems: 1
        items: {$ref: "#/$defs/nonnegative"}
      pe_train: {$ref: "#/$defs/pe_list"}
      pe_sim: {$ref: "#/$defs/pe_list"}
      a_p: {$ref: "#/$defs/radius_list"}
      seeds:
        type: array
        minItems: 1
        items: {type: integer, minimum: 0}
      noise_scaling:
        description: rotational-noise scaling of the rollouts (training is never affected)
        type: string
        enum: [fixed, stokes]
      algorithm:
        description: >-
          the learners trained at each grid point (default: [training.algorithm]); a path
          carries algorithm=<name> for learners other than ours (docs/workflow.md, Learners)
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/algorithm"}
      physics:
        description: >-
          parameter axes: lists of values of physics fields (or barrier_strength, lambda,
          set through friction_ratio), a run per combination, a path key each after the
          seed (docs/workflow.md, "Parameter axes"); the values are checked by the package
        type: object
        minProperties: 1
        additionalProperties: {$ref: "#/$defs/axis_values"}
      training:
        description: parameter axes over training fields (as physics)
        type: object
        minProperties: 1
        additionalProperties: {$ref: "#/$defs/axis_values"}
      cells:
        description: >-
          chosen combinations of parameter axes instead of (or times) their product: a list
          of mappings {axis: value} over physics and training fields ({} is the config's own
          settings, today's paths); each cell is a run per grid point (the readings study,
          docs/workflow.md, "Parameter axes")
        type: array
        minItems: 1
        items:
          type: object
          properties:
            seeds:
              description: the cell's own seeds, in place of the study's
              type: array
              minItems: 1
              items: {type: integer, minimum: 0}
            trajectories:
              description: the cell's own trajectories per radius, in place of the study's
              type: integer
              minimum: 1
          additionalProperties:
            anyOf:
              - {$ref: "#/$defs/finite"}
              - {type: string, pattern: "^[A-Za-z0-9_.+-]+$"}
      trajectories:
        description: >-
          trajectories per radius of the study's rollouts, in place of rollout.trajectories
          (a group that two studies list is simulated at the larger count)
        type: integer
        minimum: 1
      dense:
        description: >-
          an extra grid that shares omega, pe_sim and seeds (Fig. 5d), or a list of them;
          one with `cells` extends the runs of those of the study's cells only
        anyOf:
          - {$ref: "#/$defs/dense"}
          - {type: array, minItems: 1, items: {$ref: "#/$defs/dense"}}
  dense:
    type: object
    additionalProperties: false
    minProperties: 1
    properties:
      pe_train: {$ref: "#/$defs/pe_list"}
      a_p: {$ref: "#/$defs/radius_list"}
      cells:
        description: cells of the study (each as written there) whose runs this grid extends
        type: array
        minItems: 1
        items: {type: object}
  axis_values:
    type: array
    minItems: 1
    uniqueItems: true
    items:
      anyOf:
        - {$ref: "#/$defs/finite"}
        - {type: string, pattern: "^[A-Za-z0-9_.+-]+$"}

type: object
additionalProperties: false
required: [studies]
properties:
  rollout:
    type: object
    default: {}
    additionalProperties: false
    properties:
      trajectories:
        description: trajectories per radius (the paper's 10,000)
        type: integer
        minimum: 1
        default: 10000
      n_paths:
        description: sampled noise-free paths stored per trained run beside the greedy one
        type: integer
        minimum: 0
        default: 20
      root_seed:
        type: integer
        minimum: 0
        default: 0
  metrics:
    type: object
    default: {}
    additionalProperties: false
    properties:
      bins:
        type: integer
        minimum: 1
        default: 201
      t_min:
        description: >-
          lower edge of the T_w histograms: a number (the paper's 1.98), "auto" = the smallest
          mean T_w over the radii of a (run, Pe_sim), "earliest" = its earliest arrival
        default: auto
        anyOf:
          - {$ref: "#/$defs/nonnegative"}
          - {type: string, enum: [auto, earliest]}
      early_arrivals:
        description: >-
          arrivals before t_min: counted in the first bin (clip, the paper's reading) or left
          out of the histograms (drop); docs/metrics.md
        type: string
        enum: [clip, drop]
        default: clip
      t_max:
        $ref: "#/$defs/positive"
        default: 20.0
      sensitivity:
        description: >-
          true: the claims recomputed under each T_min and early-arrivals variant from the
          default cell's rollouts (rule metric_sensitivity, sabp.sensitivity;
          results/tables/metric_sensitivity.csv); absent or false: no such job
        type: boolean
      optimality_tolerance:
        description: >-
          a noise-free training has converged when T_DRL / T_A* <= 1 + tolerance (rotating
          barrier) or 1 + static (w = 0); optimality.csv's `converged` column
        type: object
        default: {}
        additionalProperties: false
        properties:
          rotating: {$ref: "#/$defs/nonnegative", default: 0.02}
          static: {$ref: "#/$defs/nonnegative", default: 0.05}
  noise_optimum:
    description: >-
      the noise-aware optimum (docs/noise_optimum.md): a stochastic DP of the noisy
      training MDP per (omega, physics axes, noise reading) of the noisy_training study's
      runs and Pe of `pe`, its controllers simulated by the simulation stage beside the
      study's learned policies at each Pe (at the training radius);
      results/tables/noise_optimum.csv. Absent: no such jobs
    type: object
    additionalProperties: false
    required: [pe]
    # the workflow's keys; the solver's (spacing, psi_nodes, ...) are generated from
    # sabp.noise_optimum.NoiseOptimumSettings
    properties:
      pe:
        description: Pe labels (under each run's noise reading) to solve and simulate at
        $ref: "#/$defs/pe_list"
      trajectories:
        description: trajectories per controller in the simulation stage
        type: integer
        minimum: 1
        default: 10000
      claim6:
        description: >-
          claim 6 (Fig. 5b) against the DP (docs/noise_optimum.md, "Claim 6"): per reading
          of `noise_readings`, the QMDP controller solved at the training radius at every
          `pe_design` and observe_psi at every `observe_psi` Pe, simulated at `pe_sim` over
          the noisy_training study's radii, their mean ESM beside the study's learners'
          ladder on common bins; results/tables/claim6_dp.csv and its figure. Absent: no
          such jobs
        type: object
        additionalProperties: false
        required: [pe_design, noise_readings]
        properties:
          pe_design:
            description: Pe labels of the QMDP rungs (inf - the noise-free DP)
            $ref: "#/$defs/pe_list"
            uniqueItems: true
          observe_psi:
            description: Pe labels of the observe_psi rungs (finite; the psi-aware reference)
            type: array
            uniqueItems: true
            items: {$ref: "#/$defs/pe"}
            default: [100]
          pe_sim:
            description: Pe of the simulation (a pe_sim of the noisy_training study)
            $ref: "#/$defs/pe"
            default: 100
          trajectories:
            description: trajectories per radius and DP rung in the simulation stage
            type: integer
            minimum: 1
            default: 1000
          noise_readings:
            description: the noise readings compared (each one of the study's runs' readings)
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string, enum: [rescaled, paper, paper_rates]}
  astar:
    type: object
    default: {}
    additionalProperties: false
    properties:
      resolution:
        type: object
        default: {}
        additionalProperties: false
        properties:
          spacing: {$ref: "#/$defs/positive"}
          n_headings: {type: integer, minimum: 2}
          steps_per_edge: {type: integer, minimum: 1}
      goal:
        type: string
        enum: [target, wall]
        default: target
  cluster:
    description: >-
      the size of the jobs a cluster is asked for (docs/cluster.md); nothing here changes a
      result. Every rule's runtime and mem_mb come from the work of its job at measured rates
      (sabp/cost.py); the keys of runtime_minutes and mem_mb are the kinds of job there
      (sabp.cost.JOB_KINDS)
    type: object
    default: {}
    additionalProperties: false
    properties:
      safety:
        description: requested runtime = start + attempt x safety x the CPU-time estimate
        $ref: "#/$defs/positive"
        default: 3
      group_limit_minutes:
        description: >-
          no bundled SLURM job (a training run's group) asks for more; a run over it goes
          out job by job, and a single job over it is an error
        $ref: "#/$defs/positive"
        default: 120
      runtime_minutes:
        description: a kind's runtime in minutes (first attempt; times the attempt after)
        type: object
        default: {}
        additionalProperties: false
        properties:
          train: {$ref: "#/$defs/positive"}
          train_learner: {$ref: "#/$defs/positive"}
          rollout: {$ref: "#/$defs/positive"}
          paths: {$ref: "#/$defs/positive"}
          astar: {$ref: "#/$defs/positive"}
          noise_optimum: {$ref: "#/$defs/positive"}
          noise_optimum_rollouts: {$ref: "#/$defs/positive"}
          noise_optimum_claim6_rollouts: {$ref: "#/$defs/positive"}
          aggregate: {$ref: "#/$defs/positive"}
          table: {$ref: "#/$defs/positive"}
          metric_sensitivity: {$ref: "#/$defs/positive"}
          figure: {$ref: "#/$defs/positive"}
      mem_mb:
        description: a kind's memory in MB
        type: object
        default: {}
        additionalProperties: false
        properties:
          train: {$ref: "#/$defs/positive"}
          train_learner: {$ref: "#/$defs/positive"}
          rollout: {$ref: "#/$defs/positive"}
          paths: {$ref: "#/$defs/positive"}
          astar: {$ref: "#/$defs/positive"}
          noise_optimum: {$ref: "#/$defs/positive"}
          noise_optimum_rollouts: {$ref: "#/$defs/positive"}
          noise_optimum_claim6_rollouts: {$ref: "#/$defs/positive"}
          aggregate: {$ref: "#/$defs/positive"}
          table: {$ref: "#/$defs/positive"}
          metric_sensitivity: {$ref: "#/$defs/positive"}
          figure: {$ref: "#/$defs/positive"}
  plots:
    type: object
    default: {}
    additionalProperties: false
    properties:
      settings:
        description: sabp.plots.DEFAULT_SETTINGS overrides (histogram bins and range come from metrics)
        type: object
        default: {}
        additionalProperties: false
        properties:
          dpi: {type: integer, minimum: 10}
          fig_width: {$ref: "#/$defs/positive"}
          font_scale: {$ref: "#/$defs/positive"}
          palette: {type: string}
          context: {type: string, enum: [paper, notebook, talk, poster]}
          style: {type: string, enum: [white, dark, whitegrid, darkgrid, ticks]}
          omega: {$ref: "#/$defs/nonnegative"}
          pe_train: {$ref: "#/$defs/pe"}
          noise_scaling: {type: string, enum: [fixed, stokes]}
          pe_sim_noisy: {$ref: "#/$defs/pe"}
          hist_radii:
            description: the radii of the T_w histograms of Fig. 4b/e
            $ref: "#/$defs/radius_list"
            default: [2.0, 3.0]
          fig5_pe_sim: {$ref: "#/$defs/pe_list"}
          fig5_pe_train: {$ref: "#/$defs/pe_list"}
          fig5_a_p: {$ref: "#/$defs/positive"}
          fig6_omegas:
            type: array
            minItems: 2
            maxItems: 2
            items: {$ref: "#/$defs/nonnegative"}
          path_a_p: {$ref: "#/$defs/positive"}
          trajectory_omegas:
            anyOf:
              - {type: "null"}
              - {type: array, minItems: 1, items: {$ref: "#/$defs/nonnegative"}}
          grid_points: {type: integer, minimum: 10}
          rolling_window: {type: integer, minimum: 1}
          rsm_cmap: {type: string}
  studies:
    description: >-
      named grids (letters, digits, _); the names the paper's figures and claims read are
      sabp.workflow_grid.STUDIES, any other name is a study of its own (its tables, and the
      figures that declare it: docs/workflow.md)
    type: object
    additionalProperties: false
    minProperties: 1
    patternProperties:
      "^[a-z][a-z0-9_]*$": {$ref: "#/$defs/grid"}
