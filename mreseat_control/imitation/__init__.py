"""The learned policy: an imitation of the per-step semi-active limit (issue 13, part 2).

features (the causal inputs), network (the perceptron and its L-BFGS-B fit), data (the
limit's per-step currents beside the features), policy (the trained policy and its JSON
file), training (``train_imitation``), controller (registry ``"imitation"``).
"""
