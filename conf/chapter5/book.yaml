# Chapter 5, §5.3.4: the book's experiments as `ailc book` runs them (ailc_cli/studies/catalogue.py).
# experiments: id, the overrides of conf/chapter5.yaml, the title and the metric of its tables, and
#   the figures its captions name (kind: signals at iteration k = first | last, metric against k,
#   joined: a signal over the iterations laid end to end); {variant} stands for each of `variants`.
# claims: the section's claims in the book's words, the figure they refer to, and the test that
#   checks them on the runs (ailc_cli/studies/claims.py: falls, worse, lower, settles).
chapter: "5.3"
experiments:
  - id: ch5_exp1_{variant}
    variants: [book, corrected]
    overrides: [exp=1]
    title: "§5.3.4 Experiment 1 ({variant})"
    metric: int_z1_sq
    figures:
      - {number: "5.3", kind: signals, names: [xh1, y_d], k: first, caption: "x̂_1,k versus y_d (k = 1)"}
      - {number: "5.4", kind: signals, names: [x1, xh1], k: first, caption: "x_1,k versus x̂_1,k (k = 1)"}
      - {number: "5.5", kind: signals, names: [v, u], k: first, caption: "The input v_k and output u_k of saturation (k = 1)"}
      - {number: "5.6", kind: signals, names: [xh1, y_d], caption: "x̂_1,k versus y_d (k = 10)"}
      - {number: "5.7", kind: signals, names: [x1, xh1], caption: "x_1,k versus x̂_1,k (k = 10)"}
      - {number: "5.8", kind: signals, names: [v, u], caption: "The input v_k and output u_k of saturation (k = 10)"}
      - {number: "5.9", kind: metric, names: [int_z1_sq], log: true, caption: "∫z_1,k² dt versus the number of iterations"}
      - {number: "5.10", kind: metric, names: [int_s2], caption: "∫s_k² dt versus the number of iterations"}
  - id: ch5_exp2_{variant}
    variants: [book, corrected]
    overrides: [exp=2]
    title: "§5.3.4 Experiment 2 ({variant})"
    metric: int_z1_sq
    figures:
      - {number: "5.11", kind: signals, names: [xh1, y_d], k: first, caption: "x̂_1,k versus y_d (k = 1)"}
      - {number: "5.12", kind: signals, names: [x1, xh1], k: first, caption: "x_1,k versus x̂_1,k (k = 1)"}
      - {number: "5.13", kind: signals, names: [v, u], k: first, caption: "The input v_k and output u_k of saturation (k = 1)"}
      - {number: "5.14", kind: signals, names: [xh1, y_d], caption: "x̂_1,k versus y_d (k = 10)"}
      - {number: "5.15", kind: signals, names: [x1, xh1], caption: "x_1,k versus x̂_1,k (k = 10)"}
      - {number: "5.16", kind: signals, names: [v, u], caption: "The input v_k and output u_k of saturation (k = 10)"}
      - {number: "5.17", kind: metric, names: [int_z1_sq], log: true, caption: "∫z_1,k² dt versus the number of iterations"}
      - {number: "5.18", kind: metric, names: [int_s2], caption: "∫s_k² dt versus the number of iterations"}
  - id: ch5_exp3
    overrides: [exp=3]
    title: "§5.3.4.2 σ-modification"
    metric: int_z1_sq
    figures:
      - {number: "5.19", kind: signals, names: [xh1, y_d], caption: "x̂_1,k versus y_d"}
      - {number: "5.20", kind: signals, names: [x1, xh1], caption: "x_1,k versus x̂_1,k"}
      - {number: "5.21", kind: signals, names: [v, u], caption: "The input v_k and output u_k of saturation"}
claims:
  - id: c5.1-{variant}
    variants: [book, corrected]
    claim: "the control performance has been improved greatly in the tenth iteration (∫z1² falls)"
    figure: "5.9"
    test: falls
    experiments: ["ch5_exp1_{variant}"]
    metric: int_z1_sq
    factor: 0.5
  - id: c5.2-{variant}
    variants: [book, corrected]
    claim: "∫s² falls along the iterations"
    figure: "5.10"
    test: falls
    experiments: ["ch5_exp1_{variant}"]
    metric: int_s2
    factor: 0.5
    rebound: 2.0
  - id: c5.3-{variant}
    variants: [book, corrected]
    claim: "improved greatly for the more complicated trajectory (∫z1²)"
    figure: "5.17"
    test: falls
    experiments: ["ch5_exp2_{variant}"]
    metric: int_z1_sq
    factor: 0.5
  - id: c5.4-{variant}
    variants: [book, corrected]
    claim: "traditional adaptive controller can't get good tracking performance; tracking error always exists periodically"
    figure: "5.19-5.21"
    test: worse
    experiments: [ch5_exp3, "ch5_exp2_{variant}"]
    metric: int_z1_sq
    factor: 5.0
