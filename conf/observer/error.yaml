# Error observer (5.87) of §5.4: ẑ' = A_c ẑ + K_o(z1 − ẑ1), A_c = A − B K_cᵀ (K_c: the controller's
# top-level key, shared with (5.95)), z1 = y − y_d measured.
module: ailc_cli.components.observers.error   # the module of its form and gains
K_o: [6.0, 9.0]         # §5.4.3: K_o = [6, 9] = [2λ, λ²]: H(s) = 1/(s + λ)² with λ = 3
