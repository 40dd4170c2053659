# fdd train defaults (DESIGN section 6; the predecessor's search space, reference/predecessor.md 5).
protocol: grouped           # grouped: held-out runs, folds by run (the headline) | paper: the paper's random window split (leaky)
folds: 5                    # outer cross-validation folds
trials: 40                  # Optuna TPE trials per study
models: [xgboost, adaboost, svm, mlp]
families: [lidar, pose, residual, temporal, map, redundancy]  # feature families selection chooses from (docs/features.md); drop one for an ablation
exclude: []                 # feature names or fnmatch patterns ('tf_speed_*') no family may offer: an ablation of single features
seed: 0
test_fraction: 0.2          # share of runs (grouped; stratified by scenario) or windows (paper) held out as the test set
validation_fraction: 0.2    # inner split of each training part, for Optuna
early_stopping_fraction: 0.1  # grouped share of the fitting data that drives XGBoost's and the MLP's early stopping
early_stopping_rounds: 30   # on mlogloss
normal_weight: 2.0          # multiplier of the balanced class weight of Normal
selection:
  threshold: 0.95           # of each pair with |Pearson| above this, one feature is dropped
  k: 50                     # features kept by the ranker's gain importance (DESIGN section 6)
  ranker:                   # the XGBoost ranking features by gain, fitted with balanced weights on training runs only;
    n_estimators: 300       # all five values are the predecessor's ranker (reference/predecessor.md, selection)
    max_depth: 6
    learning_rate: 0.05
    subsample: 0.8
    colsample_bytree: 0.8
magnitude:                  # per-class fault-size regressors (fdd.learn.magnitude), fitted when a class's training runs hold >= 3 sizes;
  n_estimators: 300         # fixed, not tuned: an assumption (a shallow, slow-learning booster), checked by the test error in metrics.json
  max_depth: 4
  learning_rate: 0.05
  subsample: 0.8
alarms:                     # the decision layer from window probabilities to alarms (fdd.learn.alarms), fitted on the folds' held-out predictions of training runs
  false_alarms_per_hour: 1.0  # budget on Normal driving (fdd train --alarm-data, else the training part's Normal runs): the raise threshold is the most sensitive that keeps it (DESIGN section 7), then the Unknown CUSUMs' drifts and levels within what it leaves
  clear_at: 0.5             # an alarm clears when P(fault) falls to this, Normal the likelier state again: the decision rule's own midpoint, not tuned
  unknown_share: 0.25       # of the budget's alarms on that Normal driving, the share (rounded down to whole alarms) the known classes' threshold leaves to the Unknown channel: without it they spend it all (README, "Unknown faults")
  novelty_features: selected_and_cross_checks  # what the "Unknown" score reads: the model's selected features and the candidate features that cross-check a sensor (map and redundancy families, noise estimates, residuals: an unseen fault shows in features no known class needs, and these are near zero in any room), the selected ones alone (selected), or every candidate feature (all: room features too, at their time in fdd diagnose); README, "Unknown faults", measures them
pruning:                    # Optuna's median stopping rule (fdd.learn.tune) on the trials of models that report a held-out log loss as they fit: a trial whose best loss so far is worse than the median of the complete trials' at the same step ends there, pruned (it counts as one of the trials); issue 30, README "Speed" measures it
  startup_trials: 5         # complete trials before any is pruned: Optuna's default
  models:                   # per model (xgboost, mlp), in its steps; a model not named is never pruned
    xgboost: {warmup: 50, interval: 10}   # boosting rounds: every trial runs 50, then a look every 10
    mlp: {warmup: 10, interval: 1}        # epochs: every trial runs 10, then a look after each
shap_windows: 1000          # stratified test windows explained by SHAP (the paper's Fig. 2)
spaces:                     # [low, high] ints or floats; a third entry "log" samples on a log scale
  xgboost:
    n_estimators: [400, 1400, 100]   # ints: a third number is the step
    max_depth: [3, 9]
    learning_rate: [0.01, 0.3, log]
    subsample: [0.6, 1.0]
    colsample_bytree: [0.6, 1.0]
    min_child_weight: [1, 7]
    gamma: [0.0, 0.5]
    reg_alpha: [0.0, 10.0]
    reg_lambda: [0.0, 10.0]
  adaboost:
    n_estimators: [50, 300, 50]
    learning_rate: [0.05, 1.0, log]
    max_depth: [1, 4]
  svm:
    C: [0.01, 100.0, log]
    gamma: [0.0001, 1.0, log]
  mlp:
    hidden: [16, 256]
    alpha: [0.000001, 0.01, log]
    learning_rate_init: [0.0001, 0.01, log]
fixed:                      # parameters that are not tuned, per model
  mlp:
    max_iter: 300           # Adam epochs at most: fdd's value since its first trainings (scikit-learn's default is 200); an assumption, not tuned
    n_iter_no_change: 10    # epochs without a better held-out log loss (by scikit-learn's tol, 1e-4) before it stops: scikit-learn's default value (its own stop waits one epoch more)
