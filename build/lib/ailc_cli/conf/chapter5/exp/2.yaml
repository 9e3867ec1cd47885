# @package _global_
# §5.3.4.1 Experiment 2 (Fig. 5.11-5.18): X_d = [sin t + sin 0.5t, cos t + 0.5 cos 0.5t], u_M = 4
experiment: {chapter: 5, number: 2, figures: "5.11-5.18"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 0.5], phase: [0.0, 0.0]}
T: 25.132               # t ∈ [0, 8π]; 8π rounded down to 25.132 so that dt = 1e-3 divides T
iterations: 10          # ten iterations
u_M: 4.0
