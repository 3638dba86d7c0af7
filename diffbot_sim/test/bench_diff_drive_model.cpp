// Micro-benchmarks of the model library (Google Benchmark). Built with the package, never run by the
// tests. Run: devel/lib/diffbot_sim/bench_diff_drive_model [--benchmark_repetitions=N]

#include <benchmark/benchmark.h>

#include <cmath>

#include "diffbot_testing/default_params.h"
#include "generic_step.h"
#include "diffbot_sim/diff_drive_model.h"
#include "diffbot_sim/simulator.h"

namespace
{
using diffbot_sim::DiffDriveModel;
using diffbot_sim::ModelParams;
using diffbot_sim::SimSettings;
using diffbot_sim::Simulator;
using diffbot_sim::WheelSpeeds;
using diffbot_testing::defaultParams;
using diffbot_testing::defaultSettings;

constexpr double kStep = 1e-3;            ///< the node's physics step (physics_rate 1000 Hz) [s]
constexpr int kStepsPerSecond = 1000;     ///< steps in one simulated second at that rate [-]
/// A curving command the loop can follow (unsaturated once settled) [rad/s].
constexpr WheelSpeeds kCommand{ 4.0, 3.0 };

/// One RK4 step of the model.
void BM_ModelStep(benchmark::State& state)
{
  DiffDriveModel model(defaultParams<ModelParams>());
  model.setWheelReferences(kCommand);
  for (auto _ : state)
  {
    model.step(kStep);
    benchmark::DoNotOptimize(model);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ModelStep);

/// The baseline: the step as it was before (the 7-vector RK4 of the textbook form, with its
/// divisions; test_diff_drive_model shows it the same to rounding).
void BM_ModelStepGenericRk4(benchmark::State& state)
{
  DiffDriveModel model(defaultParams<ModelParams>());
  model.setWheelReferences(kCommand);
  for (auto _ : state)
  {
    model.setState(diffbot_testing::previousStep(model, kStep));
    benchmark::DoNotOptimize(model);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ModelStepGenericRk4);

/// What bounded the step: cos and sin of the heading at the four RK4 stages (eq 1) by libm, one
/// pair per stage, the stage angles a little apart, as the step computed them before it took one
/// pair and angle addition (diff_drive_model.cpp, turnHeading()).
void BM_StepTrigonometry(benchmark::State& state)
{
  constexpr double kStageTurn = 1e-3;  ///< heading change between stages [rad], about omega dt / 2
  double phi = 0.3;
  for (auto _ : state)
  {
    double sum = 0.0;
    for (int stage = 0; stage < 4; ++stage)
    {
      const double angle = phi + stage * kStageTurn;
      sum += std::cos(angle) + std::sin(angle);
    }
    benchmark::DoNotOptimize(sum);
    phi += kStageTurn;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_StepTrigonometry);

/// One simulated second at physics_rate 1000 Hz: what the node does per simulated second.
void BM_SimulatedSecond(benchmark::State& state)
{
  DiffDriveModel model(defaultParams<ModelParams>());
  model.setWheelReferences(kCommand);
  for (auto _ : state)
  {
    for (int i = 0; i < kStepsPerSecond; ++i)
    {
      model.step(kStep);
    }
    benchmark::DoNotOptimize(model);
  }
  state.SetItemsProcessed(state.iterations() * kStepsPerSecond);
}
BENCHMARK(BM_SimulatedSecond)->Unit(benchmark::kMicrosecond);

/// One publication period of the simulator (10 steps with the watchdog), the command refreshed.
void BM_SimulatorPeriod(benchmark::State& state)
{
  Simulator sim(defaultParams<ModelParams>(), defaultSettings<SimSettings>());
  for (auto _ : state)
  {
    sim.commandWheels(kCommand);
    sim.advancePeriod();
    benchmark::DoNotOptimize(sim);
  }
  state.SetItemsProcessed(state.iterations() * defaultSettings<SimSettings>().stepsPerPeriod());
}
BENCHMARK(BM_SimulatorPeriod);

}  // namespace

BENCHMARK_MAIN();
