// P on the 30x30 grid (285 demonstration samples, 50 epochs): the largest grid of the paper, too
// slow for sanitizer and emulated runs, hence in the binary labelled slow.
#include <gtest/gtest.h>

#include "tests/models/potential_trainer_rig.h"

namespace rls::models {
namespace {

TEST(PotentialTrainerTest, Learns30x30Teacher) {
  potential_rig::train_and_check(30);
}

}  // namespace
}  // namespace rls::models
