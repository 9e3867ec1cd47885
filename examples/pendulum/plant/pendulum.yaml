# A damped pendulum with a delayed state (pendulum.py): a plant of the form (3.59).
#   ẋ2 = −(g/l) sin x1 − c x2 + a sin x1(t − τ(t)) + b u + d · rand · sin t
module: pendulum        # the module that computes it, found through `user=DIR`
g_over_l: 2.0           # g/l (1/s²)
damping: 0.5            # c (1/s)
delay_gain: 0.3         # a: the delayed angle's feedback (1/s²)
b: 1.0                  # input gain
d_amp: 0.2              # d: disturbance amplitude
tau: {c: 0.5, amp: 0.3, omega: 1.0}   # τ(t) = 0.5 + 0.3 sin t ∈ [0.2, 0.8] s
