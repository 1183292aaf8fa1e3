# rules of the table1 stage (to be written)
