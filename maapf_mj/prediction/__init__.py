"""Trajectory prediction of moving obstacles: AR, Kalman, particle filter, constant velocity."""
