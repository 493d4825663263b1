"""The five-layer Mamdani fuzzy neural network of the PSO-FNN controller (thesis 5.5.1).

``parameters``  the FNN's parameters and membership functions (Eqs 5-23, 5-24, Figure 5.3)
``rules``       thesis Table 5.2, grouped by consequent, and the rules the nearest sets leave
``reference``   the layer-by-layer reference evaluation (Eqs 5-21..5-27, Figure 5.4)
``learning``    the layer-5 back-propagation step (Eqs 5-28..5-31)
``kernel``      the fast per-step evaluation with its learning step (generated code, equal
                to the reference to the last bit)
``batch``       the vectorised command for many inputs and parameter sets (PSO training)
``network``     ``MamdaniFnn``: weights and ``O^4`` state, reference and fast evaluation
"""
