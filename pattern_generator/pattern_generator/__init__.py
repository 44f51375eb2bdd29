"""Walking pattern generator that follows the desired ZMP on the full H7 multibody model:
3-step trajectories connected online, validated before they run."""
