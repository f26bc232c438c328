# The paper's own A2C setting (docs/physics.md, "The learner"), to compare with the default:
#   snakemake --cores 2 --configfile config/paper-a2c.yaml
# overlays these training values on config/config.yaml (every study as there). The default
# config trains with the default learner instead; everything else is the same.
training:
  learning_rate: 1.0e-3          # decision 5, reading (b) with 1e-3 (1e-4 does not learn)
  learning_rate_final: null      # constant
  entropy_weight: 1.0e-3
  entropy_weight_final: null     # constant
  anneal_episodes: null
  gae_lambda: 1.0                # Monte-Carlo advantage G_t - V (Appendix A)
  normalize_advantage: false
  grad_clip: 0.0
  state_input: xyt               # (x, y, t), Appendix A
  policy_head: softmax           # one logit per heading (Appendix A's network)
  concentration_gain_final: 1.0  # (von_mises only)
  restarts: 1                    # one run, no pilots (the default config has three):
  pilot_episodes: null           # the settings, hence the runs' identity, of before them
