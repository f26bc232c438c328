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
  algorithm:
    description: >-
      a2c (ours), sb3_a2c or sb3_ppo (stable-baselines3's A2C and PPO at our settings),
      sb3_a2c_defaults or sb3_ppo_defaults (the same at SB3's defaults): the names of
      sabp.learners.LEARNERS (tests/test_schema_params.py keeps them equal)
    type: string
    enum: [a2c, sb3_a2c, sb3_ppo, sb3_a2c_defaults, sb3_ppo_defaults]
  optional_positive:
    anyOf: [{$ref: "#/$defs/positive"}, {type: "null"}]
  optional_nonnegative:
    anyOf: [{$ref: "#/$defs/nonnegative"}, {type: "null"}]
  pair:
    type: array
    minItems: 2
    maxItems: 2
    items: {$ref: "#/$defs/finite"}

type: object
additionalProperties: false
required: [studies]
properties:
  physics:
    description: overrides of sabp.params.PhysicsParams (noise_scaling is set per study)
    type: object
    default: {}
    additionalProperties: false
    properties:
      v0:
        description: >-
          self-propulsion speed (decision 1: 25, so that S to G takes 2 time units)
        $ref: "#/$defs/positive"
      U0:
        description: barrier height, the energy unit (0 switches the barrier off)
        $ref: "#/$defs/nonnegative"
      friction_ratio:
        description: >-
          6 pi eta d^2 v0 / U0; the translational friction is friction_ratio a_p; sets
          lambda with U0 (decision 2)
        $ref: "#/$defs/positive"
      r_orbit:
        description: distance of the barrier's peak from the origin, |x_c|
        $ref: "#/$defs/nonnegative"
      cutoff_radius:
        description: >-
          R_c: the barrier is zero beyond this distance from its peak
        $ref: "#/$defs/positive"
      sigma:
        description: width of the barrier (R_c / 2 in the paper)
        $ref: "#/$defs/positive"
      barrier_shape:
        description: >-
          the barrier's profile U / U0 at z = r^2 / (2 sigma^2) (sabp.barrier; docs/physics.md,
          "Barrier shapes"): gaussian, exp(-z) (the paper's, the default) or lorentzian,
          1 / (1 + z) (ours, not the paper's; the same curvature at the peak)
        type: string
        enum: [gaussian, lorentzian]
      alpha:
        description: >-
          realignment rate of the heading fluctuation psi (per the paper's unit d / v0 under
          noise_reading paper_rates, the default; per our time unit under rescaled and paper)
        $ref: "#/$defs/positive"
      start:
        description: S, the start position (x, y)
        $ref: "#/$defs/pair"
      goal:
        description: G, the centre of the target disc (x, y)
        $ref: "#/$defs/pair"
      wall_x:
        description: x of the absorbing wall whose arrival time and height are T_w and Y_w
        $ref: "#/$defs/finite"
      box_half_width:
        description: >-
          L: an episode ends when |x| or |y| exceeds it (decision 3)
        $ref: "#/$defs/positive"
      t_max:
        description: time limit of an episode and of a rollout
        $ref: "#/$defs/positive"
      decision_dt:
        description: Delta t, time between two decisions of the policy
        $ref: "#/$defs/positive"
      substeps:
        description: Euler substeps per decision (delta t = Delta t / substeps)
        type: integer
        minimum: 1
      target_radius_factor:
        description: target disc radius as a fraction of a_p
        $ref: "#/$defs/positive"
      heading_noise:
        description: >-
          persistent (psi carries over between decisions) or reset (psi = 0 at each
          decision, the paper's literal reading; decision 8)
        type: string
        enum: [persistent, reset]
      noise_reading:
        description: >-
          the unit of Pe and alpha (docs/physics.md, decision 9): paper_rates (both per the
          paper's unit d / v0, as its definitions say: D_R = v0 / Pe and alpha v0 per our
          time unit; the default), paper (D_R = v0 / Pe, alpha as given) or rescaled (both
          per our time unit: D_R = 1 / Pe)
        type: string
        enum: [rescaled, paper, paper_rates]
      n_actions:
        description: number of discrete headings l
        type: integer
        minimum: 2
      action_set:
        description: >-
          full_circle (l headings over 2 pi) or half_circle (the paper's literal m pi / l, m
          = 0..l; decision 4)
        type: string
        enum: [full_circle, half_circle]
  training:
    description: overrides of sabp.params.TrainingParams
    type: object
    default: {}
    additionalProperties: false
    properties:
      episodes:
        description: >-
          training episodes (the paper: 20,000)
        type: integer
        minimum: 1
      trajectories_per_episode:
        description: trajectories N per episode, one update each episode
        type: integer
        minimum: 1
      gamma:
        description: discount factor, in (0, 1]
        $ref: "#/$defs/positive"
        maximum: 1
      learning_rate:
        description: Adam's learning rate at episode 0 (linearly to learning_rate_final)
        $ref: "#/$defs/positive"
      policy_loss_weight:
        description: weight of the policy loss
        $ref: "#/$defs/positive"
      value_loss_weight:
        description: weight of the critic's loss
        $ref: "#/$defs/nonnegative"
      entropy_weight:
        description: entropy weight at episode 0 (xi of Appendix A, decision 5)
        $ref: "#/$defs/nonnegative"
      reward_scale:
        description: rewards are multiplied by this before learning
        $ref: "#/$defs/positive"
      hidden:
        description: sizes of the two hidden tanh layers
        type: array
        minItems: 2
        maxItems: 2
        items: {type: integer, minimum: 1}
      a_p:
        description: radius of the training particle
        $ref: "#/$defs/positive"
      checkpoint_every:
        description: >-
          episodes between two checkpoints (a killed training resumes from the last)
        type: integer
        minimum: 1
      keep_checkpoints:
        description: checkpoints kept on disk
        type: integer
        minimum: 1
      grad_clip:
        description: >-
          global gradient norm clipped to this (0: no clipping)
        $ref: "#/$defs/nonnegative"
      state_input:
        description: >-
          network input (decision 6): xyt (Appendix A), xy (Sec. Methods), xyt_phase and
          xy_phase add the barrier's phase (cos wt, sin wt); xy_phase drops the clock
        type: string
        enum: [xyt, xy, xyt_phase, xy_phase, xy_phase_goal]
      policy_head:
        description: >-
          our A2C's policy head: softmax (one free logit per heading) or von_mises (two
          outputs a, b; logit of heading theta_k = a cos theta_k + b sin theta_k); the
          stable-baselines3 learners keep their own head
        type: string
        enum: [softmax, von_mises]
      concentration_gain_final:
        description: >-
          von_mises only: the head's logits are multiplied by a gain (inverse temperature)
          that goes geometrically from 1 at episode 0 to this value at anneal_episodes;
          1 = no schedule
        $ref: "#/$defs/positive"
      gae_lambda:
        description: GAE lambda of the advantage; 1 = the paper's Monte-Carlo G_t - V
        $ref: "#/$defs/nonnegative"
        maximum: 1
      normalize_advantage:
        description: scale the policy's advantages to mean 0, std 1 in each episode's batch
        type: boolean
      learning_rate_final:
        description: learning rate reached linearly at anneal_episodes (null = constant)
        anyOf: [{$ref: "#/$defs/nonnegative"}, {type: "null"}]
      entropy_weight_final:
        description: entropy weight reached linearly at entropy_anneal_episodes (null = constant)
        anyOf: [{$ref: "#/$defs/nonnegative"}, {type: "null"}]
      anneal_episodes:
        description: episode at which the learning rate reaches its final value (null = the last)
        anyOf: [{type: integer, minimum: 1}, {type: "null"}]
      entropy_anneal_episodes:
        description: episode at which the entropy weight reaches its final value (null = anneal_episodes)
        anyOf: [{type: integer, minimum: 1}, {type: "null"}]
      entropy_target:
        description: >-
          nats; when set, the entropy weight adapts each episode so that the batch's mean
          policy entropy follows a target, linear from this to entropy_target_final at
          entropy_anneal_episodes (null = the weight's linear schedule)
        anyOf: [{$ref: "#/$defs/positive"}, {type: "null"}]
      entropy_target_final:
        description: target entropy (nats) at entropy_anneal_episodes
        $ref: "#/$defs/nonnegative"
      entropy_adapt_rate:
        description: change of ln(entropy weight) per episode and nat of entropy error
        $ref: "#/$defs/positive"
      eval_every_steps:
        description: >-
          decision steps between progress rows of the log (the greedy policy's time to the
          target, the training wall time), every learner (null = none)
        anyOf: [{type: integer, minimum: 1}, {type: "null"}]
      wall_budget_s:
        description: >-
          training wall time (s, over resumes) at which a run stops, at its next progress row
          (every row without eval_every_steps; null = none)
        anyOf: [{$ref: "#/$defs/positive"}, {type: "null"}]
      restarts:
        description: >-
          our A2C: pilots K trained from seeds of the run's key, the best by its greedy
          policy's return in the training MDP continued to the run's episodes (1 = no
          restarts; docs/physics.md, "Restarts")
        type: integer
        minimum: 1
      pilot_episodes:
        description: >-
          episodes of each pilot before they are scored, at most episodes (null = episodes:
          the best of K whole runs)
        anyOf: [{type: integer, minimum: 1}, {type: "null"}]
      pilot_evaluations:
        description: >-
          trajectories of the training MDP (its noise) over which a pilot's greedy return is
          averaged (noise-free, every trajectory is the same: 1 is enough)
        type: integer
        minimum: 1
      algorithm:
        description: the learner of studies that name none (default a2c, ours)
        $ref: "#/$defs/algorithm"
      sb3:
        description: >-
          the stable-baselines3 learners (sabp.params.SB3Params); null = ours' value
          (training.*) or SB3's default for the algorithm
        type: object
        additionalProperties: false
        properties:
          total_timesteps:
            description: decision steps per run (null = those of our A2C's run, same keys)
            anyOf: [{type: integer, minimum: 1}, {type: "null"}]
          n_envs:
            description: parallel sub-environments
            type: integer
            minimum: 1
          n_steps:
            description: steps per sub-environment and update (null = SB3's, A2C 5, PPO 2048)
            anyOf: [{type: integer, minimum: 1}, {type: "null"}]
          learning_rate:
            description: >-
              null: training.learning_rate
            $ref: "#/$defs/optional_positive"
          ent_coef:
            description: >-
              entropy coefficient (null: training.entropy_weight, constant)
            $ref: "#/$defs/optional_nonnegative"
          vf_coef:
            description: >-
              value-loss coefficient (null: training.value_loss_weight)
            $ref: "#/$defs/optional_nonnegative"
          max_grad_norm:
            description: >-
              gradient clipping (null: training.grad_clip; 0: none)
            $ref: "#/$defs/optional_nonnegative"
          gae_lambda:
            description: GAE lambda (null = training.gae_lambda)
            anyOf: [{$ref: "#/$defs/nonnegative", maximum: 1}, {type: "null"}]
          normalize_advantage:
            description: >-
              null: SB3's default (A2C false, PPO true)
            type: [boolean, "null"]
          use_rms_prop: {type: boolean, description: "A2C: RMSprop (SB3's default) instead of Adam"}
          batch_size: {type: integer, minimum: 1, description: PPO's minibatch}
          n_epochs: {type: integer, minimum: 1, description: PPO's epochs per update}
          clip_range: {$ref: "#/$defs/positive", description: PPO's clip range}
          defaults:
            description: >-
              what an unset value is: ours (training.*) or sb3 (SB3's documented defaults for
              the algorithm; only the values set here are passed)
            type: string
            enum: [ours, sb3]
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
  claims:
    description: >-
      how the paper's claims are decided (sabp.claims, docs/metrics.md "Claims"): each claim's
      effect per seed, its mean over seeds with a Student-t interval at `level`, and a
      verdict from the interval; practical sizes below which an effect is too small for the
      paper's figures to show, and the tolerances of the claims that give a value
    type: object
    default: {}
    additionalProperties: false
    properties:
      level:
        description: confidence level of the intervals over seeds
        type: number
        exclusiveMinimum: 0.5
        exclusiveMaximum: 1
        default: 0.95
      min_wall_fraction:
        description: a radius counts where at least this share of its trajectories reach the wall
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.5
      esm: {description: "practical size of a change of the mean ESM (claims 5b, 6)",
            type: number, exclusiveMinimum: 0, default: 0.05}
      time: {description: "practical size of a change of T_w (claims 5a, 7c): half the paper's bin",
             type: number, exclusiveMinimum: 0, default: 0.045}
      lateral: {description: "practical size of a change of std Y_w (claims 7a-b)",
                type: number, exclusiveMinimum: 0, default: 0.1}
      correlation: {description: "practical size of a Spearman rho (claims 2a, 4a)",
                    type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.3}
      overlap: {description: "RSM above which two histograms overlap (claim 4b)",
                type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.2}
      location: {description: "tolerance of a*_p against the paper's 0.6 (claim 2c)",
                 type: number, exclusiveMinimum: 0, default: 0.15}
      fastest_time: {description: "tolerance of <T_w>(a*_p) against the paper's 1.98 (claim 2b)",
                     type: number, exclusiveMinimum: 0, default: 0.02}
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
    properties:
      pe:
        description: Pe labels (under each run's noise reading) to solve and simulate at
        $ref: "#/$defs/pe_list"
      trajectories:
        description: trajectories per controller in the simulation stage
        type: integer
        minimum: 1
        default: 10000
      spacing:
        description: (x, y) node spacing (may exceed the target radius with segment_hit_test)
        $ref: "#/$defs/positive"
      psi_nodes:
        description: nodes of psi's Rouwenhorst chain (odd)
        type: integer
        minimum: 1
      phase_nodes:
        description: >-
          barrier-phase nodes; null: one per decision over a period when a period is a
          whole number of decisions (40 at w = pi, exact), else 40
        anyOf: [{type: integer, minimum: 1}, {type: "null"}]
      harmonics:
        description: Fourier harmonics of a step's end point in the heading
        type: integer
        minimum: 1
      fit_headings:
        description: headings integrated per (node, phase) for the Fourier fit
        type: integer
        minimum: 4
      segment_hit_test:
        description: exact segment-disc test for the target (else the end point in the disc)
        type: boolean
      stored_decisions:
        description: decisions whose value function the policy file keeps (null - all)
        anyOf: [{type: integer, minimum: 1}, {type: "null"}]
      within_step:
        description: >-
          model psi's fluctuation within a decision (the end point's lateral scatter, its
          correlation with the next psi, the forward shortening); false - the heading held
          at psi's conditional mean over the step (code version 1)
        type: boolean
      lateral_points:
        description: Gauss-Hermite points of the lateral scatter (odd)
        type: integer
        minimum: 1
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
      named grids; the names below are those the paper's figures and claims read, any other
      name (letters, digits, _) is a study of its own (its tables, and the figures that
      declare it: docs/workflow.md)
    type: object
    additionalProperties: false
    minProperties: 1
    patternProperties:
      "^[a-z][a-z0-9_]*$": {$ref: "#/$defs/grid"}
    properties:
      trajectories: {$ref: "#/$defs/grid"}
      sorting: {$ref: "#/$defs/grid"}
      noisy_training: {$ref: "#/$defs/grid"}
      static: {$ref: "#/$defs/grid"}
      omega_scan: {$ref: "#/$defs/grid"}
      stokes_sorting: {$ref: "#/$defs/grid"}
      learners: {$ref: "#/$defs/grid"}
