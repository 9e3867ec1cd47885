# Chapter 3 (§3.5): the book's experiments as `ailc book` runs them (ailc_cli/studies/catalogue.py).
# experiments: id, the overrides of conf/chapter3.yaml, the title and the metric of its tables, and
#   the figures its captions name (kind: signals at iteration k = first | last, metric against k,
#   joined: a signal over the iterations laid end to end); {variant} stands for each of `variants`.
# claims: the section's claims in the book's words, the figure they refer to, and the test that
#   checks them on the runs (ailc_cli/studies/claims.py: falls, worse, lower, settles).
chapter: "3"
experiments:
  - id: ch3_exp1
    overrides: [exp=1]
    title: "§3.5.1 Experiment 1"
    metric: int_s2
    figures:
      - {number: "3.4", kind: signals, names: [x1, y_d], k: first, caption: "System output y_k versus y_d (k = 1)"}
      - {number: "3.5", kind: signals, names: [x1, y_d], caption: "System output y_k versus y_d (k = 5)"}
      - {number: "3.6", kind: signals, names: [v, u], k: first, caption: "The input v_k and output u_k of dead-zone characteristic (k = 1)"}
      - {number: "3.7", kind: signals, names: [v, u], caption: "The input v_k and output u_k of dead-zone characteristic (k = 5)"}
      - {number: "3.8", kind: metric, names: [int_s2], log: true, caption: "∫s_k² dt versus the number of iterations"}
  - id: ch3_exp2
    overrides: [exp=2]
    title: "§3.5.1 Experiment 2"
    metric: int_s2
    figures:
      - {number: "3.9", kind: signals, names: [x1, y_d], k: first, caption: "System output y_k versus y_d (k = 1)"}
      - {number: "3.10", kind: signals, names: [x1, y_d], caption: "System output y_k versus y_d (k = 15)"}
      - {number: "3.11", kind: signals, names: [v, u], k: first, caption: "The input v_k and output u_k of dead-zone characteristic (k = 1)"}
      - {number: "3.12", kind: signals, names: [v, u], caption: "The input v_k and output u_k of dead-zone characteristic (k = 15)"}
      - {number: "3.13", kind: metric, names: [int_s2], log: true, caption: "∫s_k² dt versus the number of iterations"}
  - id: ch3_exp3
    overrides: [exp=3]
    title: "§3.5.1 Experiment 3"
    metric: int_s2
    figures:
      - {number: "3.14", kind: metric, names: [int_s2], log: true, caption: "∫s_k² dt versus the iterations (Exp. 3)"}
  - id: ch3_exp4
    overrides: [exp=4]
    title: "§3.5.2 adaptive NN control"
    metric: int_s2
    figures:
      - {number: "3.15", kind: signals, names: [x1, y_d], caption: "System output y_k versus y_d"}
      - {number: "3.16", kind: signals, names: [v, u], caption: "The input v_k and output u_k of dead-zone"}
claims:
  - id: c3.1
    claim: "the tracking performance has been improved through four times of learning"
    figure: "3.8"
    test: falls
    experiments: [ch3_exp1]
    metric: int_s2
    factor: 0.5
  - id: c3.2
    claim: "tracking errors decrease along the iteration axis"
    figure: "3.13"
    test: falls
    experiments: [ch3_exp2]
    metric: int_s2
    factor: 0.1
    rebound: 2.0
  - id: c3.3
    claim: "fast adaption may improve the convergence rate in terms of iteration times"
    figure: "3.13-3.14"
    test: lower
    experiments: [ch3_exp3, ch3_exp2]
    metric: int_s2
  - id: c3.4
    claim: "the adaptive NN controller performs much worse than the proposed approach"
    figure: "3.15-3.16"
    test: worse
    experiments: [ch3_exp4, ch3_exp2]
    metric: int_s2
    factor: 10.0
