"""The PSO-FNN controller of the MRE seat (thesis sections 5.4-5.5, Figure 5.2) and its training.

``parameters``  trained parameters and their versioned JSON file (save, load, packaged default)
``controller``  ``PsoFnnController``: the FNN with online back-propagation toward the desired
                current (Eqs 5-28..5-31), and the registry factory
``training``    PSO-FLC training of the membership half ranges (section 5.5, Figure 5.5)
"""
