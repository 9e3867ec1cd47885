# @package _global_
# §5.4.3 Experiment 1 (Fig. 5.23-5.29): X_d = [sin t, cos t], t ∈ [0, 4π], five iterations
experiment: {chapter: 5, number: 1, figures: "5.23-5.29"}
reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}   # y_d = sin t
x0_interval: [[-0.5, 0.5], [0.5, 1.5]]   # not given in the book: x1(0) − y_d(0), x2(0) − y_d'(0) ∈ [−0.5, 0.5] (spec decision)
