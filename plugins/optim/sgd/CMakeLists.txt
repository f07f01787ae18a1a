onsac_add_optimizer(sgd)
