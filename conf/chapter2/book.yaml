# Chapter 2 (§2.5): the book's experiments as `ailc book` runs them (ailc_cli/studies/catalogue.py).
# experiments: id, the overrides of conf/chapter2.yaml, the title and the metric of its tables, and
#   the figures its captions name (kind: signals at iteration k = first | last, metric against k,
#   joined: a signal over the iterations laid end to end); {variant} stands for each of `variants`.
# claims: the section's claims in the book's words, the figure they refer to, and the test that
#   checks them on the runs (ailc_cli/studies/claims.py: falls, worse, lower, settles).
chapter: "2"
experiments:
  - id: ch2_exp1
    overrides: [exp=1]
    title: "§2.5.1 Experiment 1"
    metric: int_s2
    figures:
      - {number: "2.4", kind: signals, names: [x1, y_d], k: first, caption: "System output y_k versus y_d (k = 1)"}
      - {number: "2.5", kind: signals, names: [x1, y_d], caption: "System output y_k versus y_d (k = 10)"}
      - {number: "2.6", kind: signals, names: [v, u], k: first, caption: "The input v_k and output u_k of dead-zone characteristic (k = 1)"}
      - {number: "2.7", kind: signals, names: [v, u], caption: "The input v_k and output u_k of dead-zone characteristic (k = 10)"}
      - {number: "2.8", kind: metric, names: [int_s2], log: true, caption: "∫s_k² dt versus the number of iterations"}
  - id: ch2_exp2
    overrides: [exp=2]
    title: "§2.5.1 Experiment 2"
    metric: int_s2
    figures:
      - {number: "2.9", kind: signals, names: [x1, y_d], k: first, caption: "System output y_k versus y_d (k = 1)"}
      - {number: "2.10", kind: signals, names: [x1, y_d], caption: "System output y_k versus y_d (k = 10)"}
      - {number: "2.11", kind: signals, names: [v, u], k: first, caption: "The input v_k and output u_k of dead-zone characteristic (k = 1)"}
      - {number: "2.12", kind: signals, names: [v, u], caption: "The input v_k and output u_k of dead-zone characteristic (k = 10)"}
      - {number: "2.13", kind: metric, names: [int_s2], log: true, caption: "∫s_k² dt versus the number of iterations"}
  - id: ch2_exp3
    overrides: [exp=3]
    title: "§2.5.2 adaptive control"
    metric: int_s2
    figures:
      - {number: "2.14", kind: signals, names: [x1, y_d], caption: "The system output y_k versus y_d"}
      - {number: "2.15", kind: signals, names: [v, u], caption: "The input v_k and output u_k of dead-zone characteristic"}
      - {number: "2.16", kind: joined, names: [s], caption: "The curve of tracking error s(t)"}
claims:
  - id: c2.1
    claim: "tracking errors decrease along the iteration axis"
    figure: "2.8"
    test: falls
    experiments: [ch2_exp1]
    metric: int_s2
    factor: 0.1
    rebound: 2.0
  - id: c2.2
    claim: "perfect tracking performance for more complicated desired trajectory"
    figure: "2.13"
    test: falls
    experiments: [ch2_exp2]
    metric: int_s2
    factor: 0.1
  - id: c2.3
    claim: "the adaptive controller is unable to achieve good tracking performance, and the tracking error exists all the time"
    figure: "2.14-2.16"
    test: worse
    experiments: [ch2_exp3, ch2_exp1]
    metric: int_s2
    factor: 10.0
