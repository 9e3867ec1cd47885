# State observer (5.12) of §5.3: X̂' = A X̂ + K0 y + B(Ψ + v), A = A0 − K0 C; K0 and the P of the
# driver of (5.36) from the LMI (5.11), Q and λ its data (§5.3.4).
module: ailc_cli.components.observers.state   # the module of its form and gains
gain: book              # book: the printed K0 = [3.2894, 2.9764], P (§5.3.4); lmi: solve (5.11) for Q (ailc_cli/components/lmi.py)
Q: [0.001, 0.002]       # §5.3.4: Q = diag(0.001, 0.002)
lam: null               # null: λ of (5.9) is a variable of the LMI, as Remark 5.1 says; a number fixes it
input: v                # v: the observer is driven by the unsaturated v, as (5.12) prints; u: by the saturated input
