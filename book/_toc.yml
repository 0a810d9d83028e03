format: jb-book
root: book/index
chapters:
  - file: notebooks/00_the_paper
  - file: notebooks/01_beam_modes
  - file: notebooks/02_reduced_model
  - file: notebooks/03_sliding_mode_control
  - file: notebooks/04_disturbance_estimator
  - file: notebooks/04b_smcde_in_action
  - file: notebooks/05_delta_and_frequency
  - file: notebooks/06_beyond_the_paper
  - file: notebooks/06b_steps_and_torque_limits
  - file: notebooks/07_successors_and_robustness
  - file: notebooks/07b_model_error_and_successors
  - file: docs/library
  - file: docs/extending
  - file: docs/limits
  - file: docs/teaching
  - file: docs/maintaining
