# @package _global_
# §4.5.1 Experiment 1 (Fig. 4.3-4.8): X_d = [sin t, cos t], five iterations on [0, 4π]
experiment: {chapter: 4, number: 1, figures: "4.3-4.8"}
reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}   # y_d = sin t
