# @package _global_
# §3.5.2 Experiment 4 (Fig. 3.15-3.16): the adaptive NN controller, X_d and gains of exp 2
defaults:
  - override /law: adaptive_ch3
experiment: {chapter: 3, number: 4, figures: "3.15-3.16"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 2.0], phase: [0.0, 0.0]}
x0_interval: [[-0.5, 0.5], [2.5, 3.5]]
iterations: 15          # not given in the book: as exp 2 (the baseline has no iteration axis; spec decision)
