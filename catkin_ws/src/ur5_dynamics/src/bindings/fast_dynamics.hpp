// The hot dynamics calls of ur5_dynamics._core.Dynamics as thin CPython methods, and the batch calls.
#pragma once

#include <pybind11/pybind11.h>

#include "ur5_dynamics/ur5_dynamics.hpp"

/// Adds mass, gravity, coriolis_torque, inverse_dynamics, mass_coriolis_torque_gravity and computed_torque (one
/// state; METH_FASTCALL methods: a float64 C-contiguous ndarray is read in place, out= is written in place) and
/// mass_batch, gravity_batch, inverse_dynamics_batch, mass_coriolis_torque_gravity_batch (GIL released, threads
/// for >= 1000 states) to the Dynamics class.
void add_fast_dynamics(pybind11::class_<ur5::Dynamics>& cls);
