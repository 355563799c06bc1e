# Sourced by the project's scripts: MPI settings for THIS kind of machine, a
# workstation or CI box (root, 2 cores, no network fabric). WORKSTATION ONLY:
# never set these for a cluster job. MPI traffic is kept on loopback, so ranks
# on different nodes could not reach each other.
#
# sbatch copies the submitting shell's environment into the job, so the job
# scripts in slurm/ clear these settings again (slurm/vibrobed_job.sh) and take
# the cluster's own from VIBROBED_SETUP. VIBROBED_WORKSTATION_ENV records what
# was set here, so that they can tell this file's values from a site's.
#
# Open MPI refuses root without the first two, and a 2-core machine runs a
# master rank plus 2 workers, which needs oversubscription.
VIBROBED_WORKSTATION_ENV=""
if [[ $(id -u) -eq 0 ]]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  VIBROBED_WORKSTATION_ENV="OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
fi
export OMPI_MCA_rmaps_base_oversubscribe=1
# No InfiniBand or other fabrics here: keep Open MPI from probing for them.
export OMPI_MCA_btl=self,vader,tcp OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo
export OMPI_MCA_pml=ob1
VIBROBED_WORKSTATION_ENV+=" OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl=self,vader,tcp"
VIBROBED_WORKSTATION_ENV+=" OMPI_MCA_btl_tcp_if_include=lo OMPI_MCA_oob_tcp_if_include=lo OMPI_MCA_pml=ob1"
export VIBROBED_WORKSTATION_ENV
