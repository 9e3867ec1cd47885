# @package _global_
# §6.5 (Fig. 6.1-6.4): q_d = [sin 2πt, cos 2πt] on [0, 2]
experiment: {chapter: 6, number: 1, figures: "6.1-6.4"}
reference:              # q1d = sin 2πt (channel 0), q2d = cos 2πt = sin(2πt + π/2) (channel 1)
  amplitude: [1.0, 1.0]
  omega: [6.283185307179586, 6.283185307179586]
  phase: [0.0, 1.5707963267948966]
  channel: [0, 1]
