"""The paper's walking controller. Imports neither MuJoCo nor the terrain module."""
