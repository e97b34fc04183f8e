// The allocation guard must catch both kinds of heap use, and each detector alone must miss one.
#include <cstdlib>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "allocation_guard.hpp"
#include "test_support.hpp"

namespace fulcrum::test {
namespace {

TEST(AllocationGuard, CatchesEigenDynamicMatrix) {
  const AllocationCounts c = countAllocations([] {
    Eigen::VectorXd v(64);
    v.setOnes();
    escape(v.data());
  });
  EXPECT_GT(c.eigen, 0U) << "EIGEN_RUNTIME_NO_MALLOC did not see a dynamic Eigen vector";
  EXPECT_TRUE(c.any());
  if (mallocCountingAvailable()) {
    EXPECT_GT(c.malloc, 0U);
  }
}

TEST(AllocationGuard, CatchesStdVectorThatEigenMisses) {
  const AllocationCounts c = countAllocations([] {
    std::vector<double> v;
    v.push_back(1.0);
    escape(v.data());
  });
  EXPECT_GT(c.operator_new, 0U) << "the counting operator new did not see std::vector";
  EXPECT_EQ(c.eigen, 0U) << "Eigen's check cannot see std::vector: that is why both detectors exist";
}

TEST(AllocationGuard, CatchesRawMallocThatOperatorNewMisses) {
  if (!mallocCountingAvailable()) {
    GTEST_SKIP() << "malloc-level counting is not available in this build (neither glibc nor a sanitizer)";
  }
  const AllocationCounts c = countAllocations([] {
    void* p = std::malloc(32);
    escape(p);
    std::free(p);
  });
  EXPECT_GT(c.malloc, 0U);
  EXPECT_EQ(c.operator_new, 0U);
}

TEST(AllocationGuard, QuietCodePassesAndFixedSizeEigenIsFree) {
  FULCRUM_EXPECT_NO_ALLOCATION({
    Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Identity();
    m *= 2.0;
    escape(m.data());
  });
}

TEST(AllocationGuard, RestoresEigenPermissionAfterwards) {
  { AllocationGuard guard; }
  EXPECT_TRUE(Eigen::internal::is_malloc_allowed());
  Eigen::VectorXd v(8);  // must not be reported (no guard open)
  v.setZero();
  EXPECT_EQ(v.sum(), 0.0);
}

}  // namespace
}  // namespace fulcrum::test
