# rules of the reduction stage (to be written)
