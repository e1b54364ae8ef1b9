#include "learning/actor_critic_agent.h"

#include "learning/actor_critic.h"

namespace dgrl {

const LowLevelSettings& ActorCriticAgent::settings() const { return parts().s; }

long long ActorCriticAgent::updates() const { return parts().updates; }

std::string ActorCriticAgent::save() const {
  torch::serialize::OutputArchive ar;
  parts().save(ar, /*policy_only=*/false);
  return archive_bytes(ar);
}

std::string ActorCriticAgent::save_policy() const {
  torch::serialize::OutputArchive ar;
  parts().save(ar, /*policy_only=*/true);
  return archive_bytes(ar);
}

void ActorCriticAgent::load(const std::string& bytes, const std::string& source) {
  read_archive(bytes, source, "learner state",
               [&](torch::serialize::InputArchive& ar) { parts().load(ar, source); });
}

}  // namespace dgrl
