"""The paper's published results (reference/paper.md section VI), to show beside ours.

All of them come from a random window split (leaky: windows of one run on both sides).
"""

from __future__ import annotations

# Table III: XGBoost on the test set, 20 cm offset: (precision, recall, F1) per class.
TABLE_III = {
    "Normal": (0.69, 0.81, 0.74),
    "Dropout": (1.00, 1.00, 1.00),
    "G_Noise": (0.86, 0.83, 0.85),
    "Lidar_Offset": (0.88, 0.90, 0.89),
    "ACC_Fault": (0.93, 0.80, 0.86),
    "Beam_Loss": (1.00, 1.00, 1.00),
}
TABLE_III_MACRO = (0.89, 0.89, 0.89)

# Table IV: test macro-F1 of the four classifiers, 20 cm offset, by fdd.learn.models name.
TABLE_IV = {"xgboost": 0.89, "adaboost": 0.8895, "svm": 0.8682, "mlp": 0.8199}

# Table V: XGBoost test F1 per class and macro, by radial offset (cm).
TABLE_V = {
    20.0: {"Normal": 0.74, "Dropout": 1.00, "G_Noise": 0.85, "Lidar_Offset": 0.89,
           "ACC_Fault": 0.86, "Beam_Loss": 1.00, "macro": 0.89},
    10.0: {"Normal": 0.66, "Dropout": 1.00, "G_Noise": 0.77, "Lidar_Offset": 0.67,
           "ACC_Fault": 0.88, "Beam_Loss": 1.00, "macro": 0.83},
    5.0: {"Normal": 0.60, "Dropout": 1.00, "G_Noise": 0.79, "Lidar_Offset": 0.68,
          "ACC_Fault": 0.78, "Beam_Loss": 1.00, "macro": 0.81},
    2.5: {"Normal": 0.54, "Dropout": 1.00, "G_Noise": 0.81, "Lidar_Offset": 0.47,
          "ACC_Fault": 0.80, "Beam_Loss": 1.00, "macro": 0.77},
}  # fmt: skip
