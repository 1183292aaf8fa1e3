# rules of the closedloop stage (to be written)
