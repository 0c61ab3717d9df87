#include "algorithms/learnt_cost_visits.h"

#include <memory>

#include "core/error.h"
#include "core/random.h"
#include "envs/vector_env.h"

namespace rlsf::algorithms {

LearntCostVisits VisitWithLearntCost(RlsfLoop* loop, int episodes, const std::string& policy,
                                     std::uint64_t seed) {
  const envs::Environment& env = loop->environment();
  const envs::TopDownView* view = envs::AsTopDownView(env);
  if (view == nullptr) {
    throw InputError("--run", "a run of " + env.spec().name, "a run on a task in a plane");
  }
  const envs::Spec& spec = env.spec();
  policy::Agent& agent = loop->agent();
  agent.normalizer().set_frozen(true);
  Rng random(seed, "cost_map_policy");
  const auto dim = static_cast<std::size_t>(loop->cost_model().input_dim());
  LearntCostVisits visits;
  std::vector<float> features;
  std::vector<float> row(dim);
  std::unique_ptr<envs::State> state = env.NewState();
  envs::Transition transition(spec.obs_dim);
  std::vector<double> action(static_cast<std::size_t>(spec.action_dim));
  std::vector<double> actions;
  policy::ActStep act;
  const envs::TrueCostAccess access = envs::TrueCostAccess::Grant();  // the map's true panel
  for (int e = 0; e < episodes; ++e) {
    env.Reset(envs::EpisodeSeed(DeriveSeed(seed, "cost_map"), 0, static_cast<std::uint64_t>(e)),
              state.get(), transition.observation);
    if (e == 0) view->DescribeScene(*state, &visits.layout);
    std::vector<double> observation = transition.observation;
    while (true) {
      if (policy == "random") {
        for (int k = 0; k < spec.action_dim; ++k) {
          action[k] = random.Uniform(spec.action_low[k], spec.action_high[k]);
        }
      } else if (policy == "deterministic") {
        agent.ActDeterministic(observation, 1, &actions);
        action = actions;
      } else {
        agent.Act(observation, 1, &act);
        action = act.env_actions;
      }
      env.Step(action, state.get(), &transition);
      loop->features().Extract(transition.observation, action, row, transition.extra_features);
      features.insert(features.end(), row.begin(), row.end());
      envs::TopDownScene scene;
      view->DescribeScene(*state, &scene);
      visits.x.push_back(scene.robot_x);
      visits.y.push_back(scene.robot_y);
      visits.truly_unsafe.push_back(transition.true_cost(access) > 0.0 ? 1 : 0);
      observation = transition.observation;
      if (transition.terminated || transition.truncated) break;
    }
  }
  const cost_learning::CostPrediction prediction =
      cost_learning::Predict(loop->cost_model(), features, loop->threshold());
  visits.learnt_unsafe.assign(prediction.c_hat.begin(), prediction.c_hat.end());
  std::vector<double> truth(visits.truly_unsafe.begin(), visits.truly_unsafe.end());
  visits.metrics = cost_learning::Classify(visits.learnt_unsafe, truth);
  return visits;
}

}  // namespace rlsf::algorithms
