# sim_backend
