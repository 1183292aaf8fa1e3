# rules of the lqr stage (to be written)
