# @package _global_
# §3.5.1 Experiment 1 (Fig. 3.4-3.8): X_d = [sin t, cos t], five iterations on [0, 4π]
experiment: {chapter: 3, number: 1, figures: "3.4-3.8"}
reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}   # y_d = sin t
