"""A random policy in the Gymnasium environment (rollsim/RolloverAvoidance-v0).

The agent sits between the driver (adversarial drives) and the actuator; a
random override flag + angle is a bad RAC: it steals authority and still lifts.

    python examples/python/gym_random.py [EPISODES]
"""

import sys

import gymnasium

import rollsim  # noqa: F401  (registers the environment)

env = gymnasium.make("rollsim/RolloverAvoidance-v0", action_type="override", suite_size=32)
episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 10
lifts = 0
for episode in range(episodes):
    obs, info = env.reset(seed=episode)
    total, steps, done = 0.0, 0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        total += reward
        steps += 1
        done = terminated or truncated
    lifts += info["lifted"]
    print(f"episode {episode}: drive {info['drive']:2d} ({info['scenario']}), {steps} steps, "
          f"return {total:8.1f}, {'wheel lift' if info['lifted'] else 'no lift'}")
print(f"{lifts} of {episodes} episodes ended in a wheel lift")
env.close()
