# Chapter 4 (§4.5): the book's experiments as `ailc book` runs them (ailc_cli/studies/catalogue.py).
# experiments: id, the overrides of conf/chapter4.yaml, the title and the metric of its tables, and
#   the figures its captions name (kind: signals at iteration k = first | last, metric against k,
#   joined: a signal over the iterations laid end to end); {variant} stands for each of `variants`.
# claims: the section's claims in the book's words, the figure they refer to, and the test that
#   checks them on the runs (ailc_cli/studies/claims.py: falls, worse, lower, settles).
chapter: "4"
experiments:
  - id: ch4_exp1
    overrides: [exp=1]
    title: "§4.5.1 Experiment 1"
    metric: int_s2
    figures:
      - {number: "4.3", kind: signals, names: [x1, y_d], k: first, caption: "System output y_k versus y_d (k = 1)"}
      - {number: "4.4", kind: signals, names: [x1, y_d], caption: "System output y_k versus y_d (k = 5)"}
      - {number: "4.5", kind: signals, names: [v, u], k: first, caption: "The input v_k and output u_k of backlash-like hysteresis (k = 1)"}
      - {number: "4.6", kind: signals, names: [v, u], caption: "The input v_k and output u_k of backlash-like hysteresis (k = 5)"}
      - {number: "4.7", kind: joined, names: [zeta], caption: "The curve of Nussbaum gain ζ"}
      - {number: "4.8", kind: metric, names: [int_s2], log: true, caption: "∫s_k² dt versus the number of iterations"}
  - id: ch4_exp2
    overrides: [exp=2]
    title: "§4.5.1 Experiment 2"
    metric: int_s2
    figures:
      - {number: "4.9", kind: signals, names: [x1, y_d], k: first, caption: "System output y_k versus y_d (k = 1)"}
      - {number: "4.10", kind: signals, names: [x1, y_d], caption: "System output y_k versus y_d (k = 10)"}
      - {number: "4.11", kind: signals, names: [v, u], k: first, caption: "The input v_k and output u_k of backlash-like hysteresis (k = 1)"}
      - {number: "4.12", kind: signals, names: [v, u], caption: "The input v_k and output u_k of backlash-like hysteresis (k = 10)"}
      - {number: "4.13", kind: joined, names: [zeta], caption: "The curve of Nussbaum gain ζ"}
      - {number: "4.14", kind: metric, names: [int_s2], log: true, caption: "∫s_k² dt versus the number of iterations"}
  - id: ch4_exp3
    overrides: [exp=3]
    title: "§4.5.1 Experiment 3"
    metric: int_s2
    figures:
      - {number: "4.15", kind: metric, names: [int_s2], log: true, caption: "∫s_k² dt versus iterations (Exp. 3)"}
  - id: ch4_exp4
    overrides: [exp=4]
    title: "§4.5.2 Nussbaum adaptive NN"
    metric: int_s2
    figures:
      - {number: "4.16", kind: signals, names: [x1, y_d], caption: "y_k versus y_d"}
      - {number: "4.17", kind: signals, names: [v, u], caption: "The input v_k and output u_k of backlash-like hysteresis"}
claims:
  - id: c4.1
    claim: "the tracking performance has been improved through four times of learning"
    figure: "4.8"
    test: falls
    experiments: [ch4_exp1]
    metric: int_s2
    factor: 0.5
  - id: c4.2
    claim: "the Nussbaum gain tends to stability in the 1st iteration"
    figure: "4.7"
    test: settles
    experiments: [ch4_exp1]
    signal: zeta
    factor: 0.1
  - id: c4.3
    claim: "the Nussbaum gain tends to stability in the 1st iteration"
    figure: "4.13"
    test: settles
    experiments: [ch4_exp2]
    signal: zeta
    factor: 0.1
  - id: c4.4
    claim: "tracking errors decrease along the iteration axis"
    figure: "4.14"
    test: falls
    experiments: [ch4_exp2]
    metric: int_s2
    factor: 0.5
    rebound: 2.0
  - id: c4.5
    claim: "larger design parameters can only decrease the index of tracking error slightly"
    figure: "4.14-4.15"
    test: lower
    experiments: [ch4_exp3, ch4_exp2]
    metric: int_s2
    only_slightly: true
  - id: c4.6
    claim: "traditional adaptive control can't achieve perfect tracking performance"
    figure: "4.16-4.17"
    test: worse
    experiments: [ch4_exp4, ch4_exp2]
    metric: int_s2
    factor: 5.0
