# Sourced by the project's scripts: MPI settings for this kind of machine.
# Open MPI refuses root without these, and a 2-core machine runs a master rank
# plus 2 workers, which needs oversubscription.
if [[ $(id -u) -eq 0 ]]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
export OMPI_MCA_rmaps_base_oversubscribe=1
# No InfiniBand or other fabrics here: keep Open MPI from probing for them.
export OMPI_MCA_btl=self,vader,tcp OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo
export OMPI_MCA_pml=ob1
