# rules of the modal stage (to be written)
