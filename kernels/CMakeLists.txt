# (kernels helper fills this in)
