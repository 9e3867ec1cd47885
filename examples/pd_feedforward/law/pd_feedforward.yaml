# @package _global_
# PD feedback plus a learning feedforward (not in the book; pd_feedforward.py):
#   v_k = u_ff,k − kp e1 − kd e2,  u_ff,k(t) = u_ff,k−1(t) − q_ff e_s,k−1(t),  u_ff,0 ≡ 0.
law:
  name: pd_feedforward
scheme: pd_feedforward  # the controller: the module pd_feedforward.py of this folder
kp: 10.0                # not in the book: the proportional feedback gain kp
kd: 5.0                 # not in the book: the derivative feedback gain kd
q_ff: 5.0               # not in the book: the feedforward's learning gain q_ff
