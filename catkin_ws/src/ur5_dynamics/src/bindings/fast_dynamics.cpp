// Thin Python methods for the one-state dynamics calls. A pybind11 method with Eigen::Ref arguments spends about a
// microsecond per call on overload dispatch, the Eigen casters and the returned matrix, more than the RNEA itself;
// these are METH_FASTCALL methods that read a float64 C-contiguous ndarray in place (anything else is converted
// once, as before), write into out= when given and otherwise allocate the one result array.
// The batch calls are ordinary pybind11 functions (the dispatch is paid once per batch) that release the GIL.
#include "fast_dynamics.hpp"

#include <pybind11/numpy.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
using py::detail::npy_api;

namespace {

constexpr int kN = ur5::kDof;
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_text(PyObject* obj) {
  const auto* a = py::detail::array_proxy(obj);
  std::ostringstream text;
  text << "(";
  for (int i = 0; i < a->nd; ++i) text << (i ? ", " : "") << a->dimensions[i];
  text << (a->nd == 1 ? ",)" : ")");
  return text.str();
}

// a float64 ndarray whose buffer can be read (or written) in place as the given C-order shape
bool is_plain(PyObject* obj, int nd, const py::ssize_t* shape, bool writeable) {
  if (!npy_api::get().PyArray_Check_(obj)) return false;
  const auto* a = py::detail::array_proxy(obj);
  const auto* descr = py::detail::array_descriptor_proxy(a->descr);
  int need = npy_api::NPY_ARRAY_C_CONTIGUOUS_ | npy_api::NPY_ARRAY_ALIGNED_;
  if (writeable) need |= npy_api::NPY_ARRAY_WRITEABLE_;
  if (a->nd != nd || descr->type_num != npy_api::NPY_DOUBLE_ || (a->flags & need) != need ||
      descr->byteorder == '>') {
    return false;
  }
  for (int i = 0; i < nd; ++i)
    if (a->dimensions[i] != shape[i]) return false;
  return true;
}

void check_finite(const double* v, py::ssize_t size, const char* what) {
  for (py::ssize_t i = 0; i < size; ++i) {
    if (!std::isfinite(v[i])) {
      std::ostringstream msg;
      msg << what << ": entry " << i << " is not finite (" << v[i] << ")";
      throw std::invalid_argument(msg.str());
    }
  }
}

// q-like argument: 6 finite values. In place for a plain (6,) float64 array; anything else array-like (a list, another
// dtype, a (6, 1) column) is converted into `holder`.
const double* vec6(PyObject* obj, const char* what, py::object& holder) {
  static const py::ssize_t shape[1] = {kN};
  const double* data;
  if (is_plain(obj, 1, shape, false)) {
    data = reinterpret_cast<const double*>(py::detail::array_proxy(obj)->data);
  } else {
    DoubleArray converted = DoubleArray::ensure(obj);
    if (!converted) throw py::type_error(std::string(what) + ": expected 6 numbers");
    const bool column = converted.ndim() == 2 && converted.shape(1) == 1;
    if (!(converted.ndim() == 1 || column) || converted.size() != kN) {
      std::ostringstream msg;
      msg << what << ": expected " << kN << " values, got ";
      if (converted.ndim() == 1) msg << converted.size();
      else msg << "an array of shape " << shape_text(converted.ptr());
      throw std::invalid_argument(msg.str());
    }
    data = converted.data();
    holder = std::move(converted);
  }
  check_finite(data, kN, what);
  return data;
}

PyObject* new_array(int nd, const py::ssize_t* shape) {
  auto& api = npy_api::get();
  PyObject* descr = api.PyArray_DescrFromType_(npy_api::NPY_DOUBLE_);
  PyObject* array = api.PyArray_NewFromDescr_(api.PyArray_Type_, descr, nd, shape, nullptr, nullptr, 0, nullptr);
  if (array == nullptr) throw py::error_already_set();
  return array;
}

// the result array: `out` itself (checked, new reference) or a new array
PyObject* result(PyObject* out, int nd, const py::ssize_t* shape, const char* what) {
  if (out == nullptr || out == Py_None) return new_array(nd, shape);
  if (!is_plain(out, nd, shape, true)) {
    std::ostringstream msg;
    msg << what << ": expected a writeable C-contiguous float64 array of shape (";
    for (int i = 0; i < nd; ++i) msg << (i ? ", " : "") << shape[i];
    msg << (nd == 1 ? ",)" : ")");
    if (npy_api::get().PyArray_Check_(out)) msg << ", got " << shape_text(out);
    throw std::invalid_argument(msg.str());
  }
  Py_INCREF(out);
  return out;
}

double* data_of(PyObject* array) { return reinterpret_cast<double*>(py::detail::array_proxy(array)->data); }

// Positional-or-keyword parameters of a METH_FASTCALL | METH_KEYWORDS method: slots[i] = the argument or nullptr.
void parse(const char* function, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames,
           const char* const* names, int n_params, int n_required, PyObject** slots) {
  if (nargs > n_params) {
    throw py::type_error(std::string(function) + "() takes at most " + std::to_string(n_params) + " arguments (" +
                         std::to_string(nargs) + " given)");
  }
  for (int i = 0; i < n_params; ++i) slots[i] = i < nargs ? args[i] : nullptr;
  if (kwnames != nullptr) {
    const Py_ssize_t n_kw = PyTuple_GET_SIZE(kwnames);
    for (Py_ssize_t k = 0; k < n_kw; ++k) {
      PyObject* key = PyTuple_GET_ITEM(kwnames, k);
      int index = -1;
      for (int i = 0; i < n_params && index < 0; ++i)
        if (PyUnicode_CompareWithASCIIString(key, names[i]) == 0) index = i;
      if (index < 0) {
        throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" +
                             py::str(key).cast<std::string>() + "'");
      }
      if (slots[index] != nullptr) {
        throw py::type_error(std::string(function) + "() got multiple values for argument '" + names[index] + "'");
      }
      slots[index] = args[nargs + k];
    }
  }
  for (int i = 0; i < n_required; ++i)
    if (slots[i] == nullptr)
      throw py::type_error(std::string(function) + "() missing required argument '" + names[i] + "'");
}

const ur5::RigidBodyChain& chain_of(PyObject* self) {
  return py::handle(self).cast<const ur5::Dynamics&>().rigid_body_chain();
}

// C++ exceptions -> Python: std::invalid_argument is ValueError, as in the pybind11 methods
template <typename F>
PyObject* guarded(F&& f) {
  try {
    return f();
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (const py::builtin_exception& e) {  // type_error, cast_error, ...
    e.set_error();
  } catch (const std::invalid_argument& e) {
    PyErr_SetString(PyExc_ValueError, e.what());
  } catch (const std::exception& e) {
    PyErr_SetString(PyExc_RuntimeError, e.what());
  }
  return nullptr;
}

const py::ssize_t kVecShape[1] = {kN};
const py::ssize_t kMatShape[2] = {kN, kN};

PyObject* fast_mass(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"q", "out"};
    PyObject* a[2];
    const ur5::RigidBodyChain& chain = chain_of(self);
    parse("mass", args, nargs, kwnames, names, 2, 1, a);
    py::object hq;
    const double* q = vec6(a[0], "q", hq);
    PyObject* out = result(a[1], 2, kMatShape, "out");
    chain.mass(q, data_of(out));
    return out;
  });
}

PyObject* fast_gravity(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"q", "out"};
    PyObject* a[2];
    const ur5::RigidBodyChain& chain = chain_of(self);
    parse("gravity", args, nargs, kwnames, names, 2, 1, a);
    py::object hq;
    const double* q = vec6(a[0], "q", hq);
    PyObject* out = result(a[1], 1, kVecShape, "out");
    chain.gravity(q, data_of(out));
    return out;
  });
}

PyObject* fast_coriolis_torque(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"q", "qd", "out"};
    PyObject* a[3];
    const ur5::RigidBodyChain& chain = chain_of(self);
    parse("coriolis_torque", args, nargs, kwnames, names, 3, 2, a);
    py::object hq, hqd;
    const double* q = vec6(a[0], "q", hq);
    const double* qd = vec6(a[1], "qd", hqd);
    PyObject* out = result(a[2], 1, kVecShape, "out");
    chain.coriolis_torque(q, qd, data_of(out));
    return out;
  });
}

PyObject* fast_inverse_dynamics(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"q", "qd", "qdd", "out"};
    PyObject* a[4];
    const ur5::RigidBodyChain& chain = chain_of(self);
    parse("inverse_dynamics", args, nargs, kwnames, names, 4, 3, a);
    py::object hq, hqd, hqdd;
    const double* q = vec6(a[0], "q", hq);
    const double* qd = vec6(a[1], "qd", hqd);
    const double* qdd = vec6(a[2], "qdd", hqdd);
    PyObject* out = result(a[3], 1, kVecShape, "out");
    chain.inverse_dynamics(q, qd, qdd, data_of(out));
    return out;
  });
}

PyObject* fast_mass_coriolis_torque_gravity(PyObject* self, PyObject* const* args, Py_ssize_t nargs,
                                            PyObject* kwnames) {
  return guarded([&] {
    static const char* const names[] = {"q", "qd", "out"};
    PyObject* a[3];
    const ur5::RigidBodyChain& chain = chain_of(self);
    parse("mass_coriolis_torque_gravity", args, nargs, kwnames, names, 3, 2, a);
    py::object hq, hqd;
    const double* q = vec6(a[0], "q", hq);
    const double* qd = vec6(a[1], "qd", hqd);
    PyObject* outs[3] = {nullptr, nullptr, nullptr};
    if (a[2] != nullptr && a[2] != Py_None) {
      if (!PyTuple_Check(a[2]) || PyTuple_GET_SIZE(a[2]) != 3)
        throw std::invalid_argument("out: expected a tuple (M, c, g) of float64 arrays (6, 6), (6,), (6,)");
      for (int i = 0; i < 3; ++i) outs[i] = PyTuple_GET_ITEM(a[2], i);
    }
    py::object M = py::reinterpret_steal<py::object>(result(outs[0], 2, kMatShape, "out[0] (M)"));
    py::object c = py::reinterpret_steal<py::object>(result(outs[1], 1, kVecShape, "out[1] (c)"));
    py::object g = py::reinterpret_steal<py::object>(result(outs[2], 1, kVecShape, "out[2] (g)"));
    chain.mass_coriolis_torque_gravity(q, qd, data_of(M.ptr()), data_of(c.ptr()), data_of(g.ptr()));
    return PyTuple_Pack(3, M.ptr(), c.ptr(), g.ptr());
  });
}

PyObject* fast_computed_torque(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) {
  return guarded([&]() -> PyObject* {
    static const char* const names[] = {"q", "qd", "q_d", "qd_d", "qdd_d", "kp", "kd", "damping", "tau_max",
                                        "tau_out"};
    PyObject* a[10];
    auto& dynamics = py::handle(self).cast<ur5::Dynamics&>();
    parse("computed_torque", args, nargs, kwnames, names, 10, 10, a);
    py::object holders[9];
    ur5::Vector6d v[9];
    for (int i = 0; i < 9; ++i) v[i] = Eigen::Map<const ur5::Vector6d>(vec6(a[i], names[i], holders[i]));
    if (!is_plain(a[9], 1, kVecShape, true)) {
      std::string got = npy_api::get().PyArray_Check_(a[9]) ? ", got " + shape_text(a[9]) : "";
      throw std::invalid_argument("tau_out: expected a writeable C-contiguous float64 array of 6 values" + got);
    }
    ur5::Vector6d tau;
    const int clamped = dynamics.computed_torque(v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], tau);
    std::copy(tau.data(), tau.data() + kN, data_of(a[9]));
    return PyLong_FromLong(clamped);
  });
}

// METH_FASTCALL | METH_KEYWORDS; the "name($self, ...)\n--\n\n" head is the signature inspect.signature reads
PyMethodDef kFastMethods[] = {
    {"mass", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(fast_mass)), METH_FASTCALL | METH_KEYWORDS,
     "mass($self, /, q, out=None)\n--\n\n"
     "Joint-space mass matrix M(q) (6, 6) by CRBA; written into out (6, 6) float64 when given."},
    {"gravity", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(fast_gravity)),
     METH_FASTCALL | METH_KEYWORDS,
     "gravity($self, /, q, out=None)\n--\n\nGravity torque g(q) (6,) by RNEA; written into out (6,) when given."},
    {"coriolis_torque", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(fast_coriolis_torque)),
     METH_FASTCALL | METH_KEYWORDS,
     "coriolis_torque($self, /, q, qd, out=None)\n--\n\n"
     "C(q, qd) @ qd (6,) by RNEA (no gravity, qdd = 0); written into out (6,) when given."},
    {"inverse_dynamics", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(fast_inverse_dynamics)),
     METH_FASTCALL | METH_KEYWORDS,
     "inverse_dynamics($self, /, q, qd, qdd, out=None)\n--\n\n"
     "tau = M qdd + C qd + g (6,), recursive Newton-Euler; written into out (6,) when given."},
    {"mass_coriolis_torque_gravity",
     reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(fast_mass_coriolis_torque_gravity)),
     METH_FASTCALL | METH_KEYWORDS,
     "mass_coriolis_torque_gravity($self, /, q, qd, out=None)\n--\n\n"
     "(M (6, 6), C qd (6,), g (6,)) with the link transforms computed once; out: a tuple of three arrays to fill."},
    {"computed_torque", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(fast_computed_torque)),
     METH_FASTCALL | METH_KEYWORDS,
     "computed_torque($self, /, q, qd, q_d, qd_d, qdd_d, kp, kd, damping, tau_max, tau_out)\n--\n\n"
     "Computed-torque law tau = M (qdd_d + kd (qd_d - qd) + kp (q_d - q)) + C qd + g + damping qd, clamped to\n"
     "+-tau_max, written into the float64 array tau_out (6,) without allocating; returns the number of\n"
     "clamped joints. One RNE call: the simulator's 1 kHz controller hot path."},
};

// ---- batches ---------------------------------------------------------------------------------------------------

// (N, 6) float64 C-order, every entry finite; `like` > = 0 requires N == like
DoubleArray rows6(const py::object& obj, const char* what, py::ssize_t like = -1, const char* like_name = "") {
  DoubleArray a = DoubleArray::ensure(obj);
  if (!a) throw py::type_error(std::string(what) + ": expected an array of shape (N, 6)");
  if (a.ndim() != 2 || a.shape(1) != kN || (like >= 0 && a.shape(0) != like)) {
    std::ostringstream msg;
    msg << what << ": expected shape (" << (like >= 0 ? std::to_string(like) : std::string("N")) << ", " << kN
        << ")" << (like >= 0 ? std::string(" like ") + like_name : std::string()) << ", got " << shape_text(a.ptr());
    throw std::invalid_argument(msg.str());
  }
  const double* d = a.data();
  for (py::ssize_t k = 0; k < a.shape(0); ++k) {
    for (int i = 0; i < kN; ++i) {
      if (!std::isfinite(d[k * kN + i])) {
        std::ostringstream msg;
        msg << what << "[" << k << "]: entry " << i << " is not finite (" << d[k * kN + i] << ")";
        throw std::invalid_argument(msg.str());
      }
    }
  }
  return a;
}

py::object batch_result(const py::object& out, std::initializer_list<py::ssize_t> shape, const char* what) {
  const std::vector<py::ssize_t> dims(shape);
  return py::reinterpret_steal<py::object>(result(out.is_none() ? nullptr : out.ptr(),
                                                  static_cast<int>(dims.size()), dims.data(), what));
}

int thread_count(int threads) {
  if (threads < 0) {
    throw std::invalid_argument("threads: expected >= 0 (0: automatic), got " + std::to_string(threads));
  }
  return threads;
}

// pybind11 keeps a pointer to a docstring: these live as long as the module
const char* batch_doc(const char* head) {
  static std::vector<std::unique_ptr<std::string>> docs;
  docs.push_back(std::make_unique<std::string>(std::string(head) +
                                               "\nthreads: 0 = automatic (one below 1000 states, else one per "
                                               "core); the numbers do not depend on it. The GIL is released "
                                               "while it runs."));
  return docs.back()->c_str();
}

}  // namespace

void add_fast_dynamics(py::class_<ur5::Dynamics>& cls) {
  auto* type = reinterpret_cast<PyTypeObject*>(cls.ptr());
  for (PyMethodDef& def : kFastMethods) {
    py::object descriptor = py::reinterpret_steal<py::object>(PyDescr_NewMethod(type, &def));
    if (!descriptor) throw py::error_already_set();
    py::setattr(cls, def.ml_name, descriptor);
  }
  cls.def("mass_batch", [](const ur5::Dynamics& d, const py::object& Q, const py::object& out, int threads) {
           const int n_threads = thread_count(threads);
           const DoubleArray q = rows6(Q, "Q");
           const py::ssize_t n = q.shape(0);
           py::object M = batch_result(out, {n, kN, kN}, "out");
           double* dst = data_of(M.ptr());
           {
             py::gil_scoped_release release;
             d.rigid_body_chain().mass_batch(n, q.data(), dst, n_threads);
           }
           return M;
         }, py::arg("Q"), py::arg("out") = py::none(), py::arg("threads") = 0,
         batch_doc("M for every row of Q (N, 6): (N, 6, 6)."));
  cls.def("gravity_batch", [](const ur5::Dynamics& d, const py::object& Q, const py::object& out, int threads) {
           const int n_threads = thread_count(threads);
           const DoubleArray q = rows6(Q, "Q");
           const py::ssize_t n = q.shape(0);
           py::object g = batch_result(out, {n, kN}, "out");
           double* dst = data_of(g.ptr());
           {
             py::gil_scoped_release release;
             d.rigid_body_chain().gravity_batch(n, q.data(), dst, n_threads);
           }
           return g;
         }, py::arg("Q"), py::arg("out") = py::none(), py::arg("threads") = 0,
         batch_doc("g for every row of Q (N, 6): (N, 6)."));
  cls.def("inverse_dynamics_batch", [](const ur5::Dynamics& d, const py::object& Q, const py::object& QD,
                                       const py::object& QDD, const py::object& out, int threads) {
           const int n_threads = thread_count(threads);
           const DoubleArray q = rows6(Q, "Q");
           const py::ssize_t n = q.shape(0);
           const DoubleArray qd = rows6(QD, "QD", n, "Q");
           const DoubleArray qdd = rows6(QDD, "QDD", n, "Q");
           py::object tau = batch_result(out, {n, kN}, "out");
           double* dst = data_of(tau.ptr());
           {
             py::gil_scoped_release release;
             d.rigid_body_chain().inverse_dynamics_batch(n, q.data(), qd.data(), qdd.data(), dst,
                                                         n_threads);
           }
           return tau;
         }, py::arg("Q"), py::arg("QD"), py::arg("QDD"), py::arg("out") = py::none(), py::arg("threads") = 0,
         batch_doc("RNEA for every row of Q, QD, QDD (N, 6): tau (N, 6)."));
  cls.def("mass_coriolis_torque_gravity_batch", [](const ur5::Dynamics& d, const py::object& Q, const py::object& QD,
                                                   int threads) {
           const int n_threads = thread_count(threads);
           const DoubleArray q = rows6(Q, "Q");
           const py::ssize_t n = q.shape(0);
           const DoubleArray qd = rows6(QD, "QD", n, "Q");
           py::object none = py::none();
           py::object M = batch_result(none, {n, kN, kN}, "M");
           py::object c = batch_result(none, {n, kN}, "c");
           py::object g = batch_result(none, {n, kN}, "g");
           double *pM = data_of(M.ptr()), *pc = data_of(c.ptr()), *pg = data_of(g.ptr());
           {
             py::gil_scoped_release release;
             d.rigid_body_chain().mass_coriolis_torque_gravity_batch(n, q.data(), qd.data(), pM, pc, pg,
                                                                     n_threads);
           }
           return py::make_tuple(M, c, g);
         }, py::arg("Q"), py::arg("QD"), py::arg("threads") = 0,
         batch_doc("(M (N, 6, 6), C qd (N, 6), g (N, 6)) for every row of Q, QD (N, 6)."));
}
