# @package _global_
# §5.3.4.2 Experiment 3 (Fig. 5.19-5.21): the σ-modification adaptive NN baseline, X_d of exp 2
defaults:
  - override /law: adaptive_ch5
experiment: {chapter: 5, number: 3, figures: "5.19-5.21"}
reference: {amplitude: [1.0, 1.0], omega: [1.0, 0.5], phase: [0.0, 0.0]}
T: 25.132               # not given in the book: the interval of exp 2, t ∈ [0, 8π]
iterations: 10          # not given in the book: as many "iterations" as exp 2 (no iteration axis)
u_M: 3.5                # u_M = 3.5
