# Chapter 6 (§6.5): the book's experiments as `ailc book` runs them (ailc_cli/studies/catalogue.py).
# experiments: id, the overrides of conf/chapter6.yaml, the title and the metric of its tables, and
#   the figures its captions name (kind: signals at iteration k = first | last, metric against k,
#   joined: a signal over the iterations laid end to end); {variant} stands for each of `variants`.
# claims: the section's claims in the book's words, the figure they refer to, and the test that
#   checks them on the runs (ailc_cli/studies/claims.py: falls, worse, lower, settles).
chapter: "6"
experiments:
  - id: ch6_{variant}
    variants: [book, corrected]
    overrides: []
    title: "§6.5 ({variant})"
    metric: int_e_q1_sq
    figures:
      - {number: "6.1", kind: signals, names: [q_1, yd_1, q_2, yd_2], k: first, caption: "q_1,k and q_2,k versus q_1d and q_2d (k = 1)"}
      - {number: "6.2", kind: signals, names: [q_1, yd_1, q_2, yd_2], caption: "q_1,k and q_2,k versus q_1d and q_2d (k = 10)"}
      - {number: "6.3", kind: metric, names: [int_e_q1_sq], log: true, caption: "∫(q_1,k − q_1d)² dt versus the iterations"}
      - {number: "6.4", kind: metric, names: [int_e_q2_sq], log: true, caption: "∫(q_2,k − q_2d)² dt versus the iterations"}
claims:
  - id: c6.1-{variant}
    variants: [book, corrected]
    claim: "tracking errors decrease along the iteration axis (joint 1)"
    figure: "6.3"
    test: falls
    experiments: ["ch6_{variant}"]
    metric: int_e_q1_sq
    factor: 0.1
    rebound: 2.0
  - id: c6.2-{variant}
    variants: [book, corrected]
    claim: "tracking errors decrease along the iteration axis (joint 2)"
    figure: "6.4"
    test: falls
    experiments: ["ch6_{variant}"]
    metric: int_e_q2_sq
    factor: 0.1
    rebound: 2.0
