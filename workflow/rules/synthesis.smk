# rules of the synthesis stage (to be written)
