#pragma once
/// @file
/// Evaluation fixtures: the oracle model (answers from the exact planner's plan) and the
/// fault-injecting model client (simulated failure modes), for benchmarks and tests.
#include <bimanual/eval/fault_model.hpp>
#include <bimanual/eval/oracle_model.hpp>
