# @package _global_
# §5.3.4.1 Experiment 1 (Fig. 5.3-5.10): X_d = [sin t, cos t], u_M = 1.3
experiment: {chapter: 5, number: 1, figures: "5.3-5.10"}
reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}   # y_d = sin t
u_M: 1.3
