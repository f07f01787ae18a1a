onsac_add_optimizer(adam)
