# rules of the figures_modal stage (to be written)
