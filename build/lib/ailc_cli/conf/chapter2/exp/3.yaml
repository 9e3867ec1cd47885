# @package _global_
# §2.5.2 Experiment 3 (Fig. 2.14-2.16): the σ-modification adaptive controller, X_d = [sin t, cos t]
defaults:
  - override /law: adaptive_ch2
experiment: {chapter: 2, number: 3, figures: "2.14-2.16"}
reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}
