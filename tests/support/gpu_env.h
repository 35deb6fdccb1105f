#pragma once
// One Vulkan context per test process, with the validation layer on (SPT_VALIDATION=1 is set
// by CTest; tests also force it). Tests call expectNoValidationErrors() at their end, and the
// environment fails the process if any validation error was reported.
#include <gtest/gtest.h>

#include "engine/vk/context.h"

namespace spt::test {

// The shared context (created on first use).
vk::Context& gpu();
// Fails the current test if the validation layer reported errors since the last call.
void expectNoValidationErrors();

}  // namespace spt::test
