# rules of the tables stage (to be written)
