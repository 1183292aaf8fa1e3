# rules of the figures_control stage (to be written)
