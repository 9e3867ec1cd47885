# @package _global_
# §4.5.2 Experiment 4 (Fig. 4.16-4.17): the Nussbaum adaptive NN controller, X_d and gains of exp 2
defaults:
  - override /law: adaptive_ch4
experiment: {chapter: 4, number: 4, figures: "4.16-4.17"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 0.5], phase: [0.0, 0.0]}
x0_interval: [[-0.5, 0.5], [1.0, 2.0]]
iterations: 10          # not given in the book: as exp 2 (the baseline has no iteration axis; spec decision)
T: 25.132               # [0, 8π], as exp 2
k1: 3.0                 # as exp 2
nn:
  phi:
    neurons: 10         # as exp 2
    centres: [2.0, 3.0, 2.0, 3.0, 2.0]
