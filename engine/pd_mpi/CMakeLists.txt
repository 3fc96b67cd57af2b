# engine/pd_mpi: registered here
