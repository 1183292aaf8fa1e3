# rules of the montecarlo stage (to be written)
