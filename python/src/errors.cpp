// sens python: sens::Error as Python exceptions.
//
//   invalid_input, not_found, plugin, unsupported  ->  sens.InputError    (a ValueError)
//   integration, device, cancelled                 ->  sens.EngineError   (a RuntimeError)
//
// The message is the engine's one line; the exception's `kind` attribute is the ErrorKind's identifier
// ("invalid_input", "not_found", ...).
// Errors stay exceptions of the call that caused them: the interpreter and every loaded plugin
// remain usable.
#include <sens/error.hpp>

#include "bindings.hpp"

namespace sens::python {

namespace {

bool is_input_kind(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::invalid_input:
    case ErrorKind::not_found:
    case ErrorKind::plugin:
    case ErrorKind::unsupported:
      return true;
    case ErrorKind::integration:
    case ErrorKind::device:
    case ErrorKind::cancelled:
      return false;
  }
  return false;
}

// The ErrorKind as its identifier (to_string() spells it in words for messages).
const char* kind_name(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::invalid_input:
      return "invalid_input";
    case ErrorKind::not_found:
      return "not_found";
    case ErrorKind::plugin:
      return "plugin";
    case ErrorKind::unsupported:
      return "unsupported";
    case ErrorKind::integration:
      return "integration";
    case ErrorKind::device:
      return "device";
    case ErrorKind::cancelled:
      return "cancelled";
  }
  return "unknown";
}

// Owned by the module object (as its attributes) for the life of the interpreter.
PyObject* g_input_error = nullptr;
PyObject* g_engine_error = nullptr;

void raise(PyObject* type, const Error& e) {
  py::object exc = py::reinterpret_steal<py::object>(PyObject_CallFunction(type, "s", e.what()));
  if (!exc) return;  // the call failed and set its own exception
  exc.attr("kind") = kind_name(e.kind());
  if (const auto* ie = dynamic_cast<const IntegrationError*>(&e)) {
    exc.attr("status") = to_string(ie->status());
    exc.attr("t_end") = ie->t_end();
  }
  PyErr_SetObject(type, exc.ptr());
}

}  // namespace

void bind_errors(py::module_& m) {
  g_input_error = PyErr_NewExceptionWithDoc(
      "sens.InputError",
      "Bad input: a value of the wrong shape or out of range, an unknown model, backend, parameter or option, a "
      "plugin that does not load, or a request the backend cannot serve. A ValueError; `kind` is the engine's "
      "error kind (invalid_input, not_found, plugin, unsupported).",
      PyExc_ValueError, nullptr);
  g_engine_error = PyErr_NewExceptionWithDoc(
      "sens.EngineError",
      "The engine could not finish: a numerical failure of the integration (step-size underflow, too many steps, "
      "non-finite values), a device error, or a cancellation. A RuntimeError; `kind` is the engine's error kind "
      "(integration, device, cancelled).",
      PyExc_RuntimeError, nullptr);
  if (!g_input_error || !g_engine_error) throw py::error_already_set();
  m.attr("InputError") = py::reinterpret_steal<py::object>(g_input_error);
  m.attr("EngineError") = py::reinterpret_steal<py::object>(g_engine_error);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      raise(is_input_kind(e.kind()) ? g_input_error : g_engine_error, e);
    }
  });
}

}  // namespace sens::python
