# rules of the figures_robustness stage (to be written)
