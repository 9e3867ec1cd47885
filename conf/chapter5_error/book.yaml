# Chapter 5, §5.4: the book's experiments as `ailc book` runs them (ailc_cli/studies/catalogue.py).
# experiments: id, the overrides of conf/chapter5_error.yaml, the title and the metric of its tables, and
#   the figures its captions name (kind: signals at iteration k = first | last, metric against k,
#   joined: a signal over the iterations laid end to end); {variant} stands for each of `variants`.
# claims: the section's claims in the book's words, the figure they refer to, and the test that
#   checks them on the runs (ailc_cli/studies/claims.py: falls, worse, lower, settles).
chapter: "5.4"
experiments:
  - id: ch5_error_exp1_{variant}
    variants: [book, corrected]
    overrides: [exp=1]
    title: "§5.4 Experiment 1 ({variant})"
    metric: int_z1_sq
    figures:
      - {number: "5.23", kind: signals, names: [x1, y_d], k: first, caption: "x_1,k versus y_d (k = 1)"}
      - {number: "5.24", kind: signals, names: [xh1, y_d], k: first, caption: "x̂_1,k versus y_d (k = 1)"}
      - {number: "5.25", kind: signals, names: [u], k: first, caption: "Control input u_k (k = 1)"}
      - {number: "5.26", kind: signals, names: [x1, y_d], caption: "x_1,k versus y_d (k = 5)"}
      - {number: "5.27", kind: signals, names: [xh1, y_d], caption: "x̂_1,k versus y_d (k = 5)"}
      - {number: "5.28", kind: signals, names: [u], caption: "Control input u_k (k = 5)"}
      - {number: "5.29", kind: metric, names: [int_z1_sq], log: true, caption: "∫z_1,k² dt versus the number of iterations"}
  - id: ch5_error_exp2_{variant}
    variants: [book, corrected]
    overrides: [exp=2]
    title: "§5.4 Experiment 2 ({variant})"
    metric: int_z1_sq
    figures:
      - {number: "5.30", kind: signals, names: [x1, y_d], k: first, caption: "x_1,k versus y_d (k = 1)"}
      - {number: "5.31", kind: signals, names: [xh1, y_d], k: first, caption: "x̂_1,k versus y_d (k = 1)"}
      - {number: "5.32", kind: signals, names: [u], k: first, caption: "Control input u_k (k = 1)"}
      - {number: "5.33", kind: signals, names: [x1, y_d], caption: "x_1,k versus y_d (k = 10)"}
      - {number: "5.34", kind: signals, names: [xh1, y_d], caption: "x̂_1,k versus y_d (k = 10)"}
      - {number: "5.35", kind: signals, names: [u], caption: "Control input u_k (k = 10)"}
      - {number: "5.36", kind: metric, names: [int_z1_sq], log: true, caption: "∫z_1,k² dt versus the number of iterations"}
claims:
  - id: c5.5-{variant}
    variants: [book, corrected]
    claim: "the error observer based AILC learns (∫z1² falls)"
    figure: "5.29"
    test: falls
    experiments: ["ch5_error_exp1_{variant}"]
    metric: int_z1_sq
    factor: 0.5
    rebound: 2.0
  - id: c5.6-{variant}
    variants: [book, corrected]
    claim: "good control effect for more complex desired reference trajectory (∫z1² falls)"
    figure: "5.36"
    test: falls
    experiments: ["ch5_error_exp2_{variant}"]
    metric: int_z1_sq
    factor: 0.5
