# @package _global_
# §2.5.1 Experiment 1 (Fig. 2.4-2.8): X_d = [sin t, cos t]
experiment: {chapter: 2, number: 1, figures: "2.4-2.8"}
reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}   # y_d = sin t
