# @package _global_
# §5.4.3 Experiment 2 (Fig. 5.30-5.36): X_d = [sin t + cos 0.5t, cos t − 0.5 sin 0.5t], t ∈ [0, 8π]
experiment: {chapter: 5, number: 2, figures: "5.30-5.36"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 0.5], phase: [0.0, 1.5707963267948966]}   # cos 0.5t = sin(0.5t + π/2)
T: 25.132               # t ∈ [0, 8π]; 8π rounded down to 25.132 so that dt = 1e-3 divides T
iterations: 10          # not given in the book ("runs repeatedly"): Fig. 5.33-5.35 show k = 10
x0_interval: [[0.5, 1.5], [0.5, 1.5]]    # not given in the book: x1(0) − y_d(0), x2(0) − y_d'(0) ∈ [−0.5, 0.5], X_d(0) = [1, 1] (spec decision)
