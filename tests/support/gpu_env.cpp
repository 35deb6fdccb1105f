#include "support/gpu_env.h"

#include <memory>

namespace spt::test {
namespace {

std::unique_ptr<vk::Context>& slot() {
  static std::unique_ptr<vk::Context> ctx;
  return ctx;
}
uint32_t g_seenErrors = 0;

class GpuEnvironment : public ::testing::Environment {
 public:
  void TearDown() override {
    if (slot()) {
      EXPECT_EQ(slot()->validationErrorCount(), 0u) << "Vulkan validation errors were reported";
      slot().reset();
    }
  }
};
const auto* g_env = ::testing::AddGlobalTestEnvironment(new GpuEnvironment);

}  // namespace

vk::Context& gpu() {
  if (!slot()) {
    vk::ContextOptions o = vk::ContextOptions::fromEnvironment();
    o.validation = true;
    slot() = std::make_unique<vk::Context>(o);
  }
  return *slot();
}

void expectNoValidationErrors() {
  if (!slot()) return;
  const uint32_t n = slot()->validationErrorCount();
  EXPECT_EQ(n, g_seenErrors) << "Vulkan validation errors during this test";
  g_seenErrors = n;
}

}  // namespace spt::test
