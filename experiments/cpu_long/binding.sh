#!/usr/bin/env bash
# Which part of the budget binds (issue: a laptop that learns to get up, §5), measured: from a finished
# PPO row's checkpoint at half its iterations, the same number of further iterations in several arms,
# each changing one part of the budget, every arm from the same weights with a fresh optimiser at the preset's
# learning rate (algo.init_from_learning_rate=preset, as the committed arms ran):
#   same        the row as it is (the control)
#   updates_x2  twice the gradient updates on the same samples (num_learning_epochs 5 -> 10)
#   samples_x2  twice the samples per update (1024 envs instead of 512; the same updates)
#   entropy_x4  more exploration (entropy_coef 0.005 -> 0.02)
#   kl_x4       a larger step per update (the adaptive learning rate's desired_kl 0.01 -> 0.04: the rows'
#               rate sits at 1e-5..1e-4, held down by the KL, so more epochs alone move the policy no further)
# and a probe arm that changes one setting of the row instead of the budget (run it by name):
#   action_rate_tenth  the fallen episodes' largest penalty a tenth as strong
#                      (penalty_action_rate_before_stand -2 -> -0.2): does it hold a rise back?
#   normalizer_all     the actor's observation statistics from every transition (algo.actor_normalizer_episodes=all)
#                      instead of tracking ones only: under the tracking-only statistics a lying robot's
#                      inputs reach 20-45 standard deviations
#   getup_starts       fallen episodes start anywhere along the released policy's get-ups
#                      (getup_states.py's file) instead of lying: is finding a whole rise what binds?
#                      Its training columns count other starts; its evaluation, the same held-out ones.
#   patience_10s       a fallen episode ends by bad tracking after 10 s of it instead of the paper's 3 s
#                      (the episode's length): lying pays about -2.2/s, so ending at 3 s is an escape
#                      that a rise has to beat; with 10 s there is none, and three times as long to rise
#   gamma_0995         a longer horizon (gamma 0.99 -> 0.995): at 0.99 the released rise is worth only
#                      3.5 more than lying from the held-out states, at 0.995 8.2 (stand_value.py)
#   lam_099            longer credit (GAE lambda 0.95 -> 0.99): at 0.95 the steps of the row's own stands
#                      from late in a rise get advantages only 0.22 std above those of its failed tries,
#                      at 0.99 0.40 std (stand_value.py --lam)
# An arm that gains more than `same` per iteration names what binds; binding_table.py tabulates them.
#   bash experiments/cpu_long/binding.sh SEED ROW [ARM ...]        (BRANCH=250 iterations by default;
#   another BRANCH writes its arms to binding_<row>_s<seed>_branch<BRANCH>/)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
seed=${1:?usage: binding.sh SEED ROW [ARM ...]}
row=${2:?usage: binding.sh SEED ROW [ARM ...]}
shift 2
clip=${KFA_969:-$repo/../shared/motions/kfa969_single_leg_stance_qpos.npz}
compute=${COMPUTE:-cpu_long}
branch=${BRANCH:-250}
source "$repo/experiments/cpu_long/rows.sh"
known_row "$row"
declare -A ARM=(
  [same]=""
  [updates_x2]="algo.runner.algorithm.num_learning_epochs=10"
  [samples_x2]="env.num_envs=$(($(preset num_envs) * 2))"
  [entropy_x4]="algo.runner.algorithm.entropy_coef=0.02"
  [kl_x4]="algo.runner.algorithm.desired_kl=0.04"
  [action_rate_tenth]="reward.terms.penalty_action_rate_before_stand.weight=-0.2"
  [patience_10s]="termination.terms.bad_tracking.patience_s=10.0"
  [normalizer_all]="algo.actor_normalizer_episodes=all"
  [gamma_0995]="algo.runner.algorithm.gamma=0.995"
  [lam_099]="algo.runner.algorithm.lam=0.99"
  [getup_starts]="recovery.fallen.path=$repo/experiments/cpu_long/getup_states/kfa969_single_leg_stance_getups.npz"
)
arms=("$@")
[ ${#arms[@]} -eq 0 ] && arms=(same updates_x2 samples_x2 entropy_x4)
for a in "${arms[@]}"; do [ -n "${ARM[$a]+set}" ] || { echo "unknown arm $a; known: ${!ARM[*]}" >&2; exit 2; }; done
args=${V[$row]}
[[ $args != *fast_sac* && $args != *@stage1@* && $args != *@tracking@* ]] || { echo "binding.sh takes a one-stage PPO row, not $row" >&2; exit 2; }
# fallen starts from the branch's first step (the row had them from its first quarter on)
[[ $args != *recover_tracking_first* ]] || args="$args recovery.fallen_starts_after_steps=0"
data="$repo/outputs/cpu_long/$(basename "$clip" .npz)"
start=$(checkpoint "$data/${row}_s$seed" "$half")
[ -n "$start" ] || { echo "binding.sh needs ${row}_s$seed's model_$half.pt: run 'bash experiments/cpu_long/run.sh $seed $row' first" >&2; exit 2; }
# the default branch's arms share one folder (one table); a longer or shorter branch gets its own
folder="$data/binding_${row}_s$seed"
[ "$branch" = 250 ] || folder="${folder}_branch$branch"
for a in "${arms[@]}"; do
  out="$folder/$a"
  if [ -f "$out/metrics.json" ]; then echo "skip $out (done)"; continue; fi
  rm -rf "$out"  # an arm is short (well under an hour): a killed one starts again
  echo "== $row seed $seed, arm $a, $branch iterations from $start -> $out"
  # shellcheck disable=SC2086
  python -m kfa.run $args ${ARM[$a]} "algo.init_from=$start" algo.init_from_learning_rate=preset "compute=$compute" "compute.iterations=$branch" \
    "seed=$seed" "motion.path=$clip" "hydra.run.dir=$out"
done
