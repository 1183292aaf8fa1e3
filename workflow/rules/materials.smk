# rules of the materials stage (to be written)
