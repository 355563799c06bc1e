// main() of archive_tests: MPI is initialised once for every test file
// (Archive::Create is collective, here over MPI_COMM_SELF).
#include <gtest/gtest.h>

#include <boost/mpi/environment.hpp>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // Listing the tests (gtest_discover_tests) needs no MPI.
#ifdef GTEST_FLAG_GET
  const bool listing = GTEST_FLAG_GET(list_tests);
#else
  const bool listing = ::testing::GTEST_FLAG(list_tests);
#endif
  if (listing) return RUN_ALL_TESTS();
  boost::mpi::environment env(argc, argv);
  return RUN_ALL_TESTS();
}
