// A backend object owned by a test: sens::backends::<name>::create() wrapped so that it passes
// where a `const sens::SensitivityBackend&` is expected (sens::propagate(d, backend, p)).
#pragma once

#include <memory>
#include <sens/backend.hpp>
#include <utility>

namespace sens_test {

class OwnedBackend {
 public:
  explicit OwnedBackend(std::unique_ptr<sens::SensitivityBackend> b) : m_b(std::move(b)) {}
  operator const sens::SensitivityBackend&() const { return *m_b; }  // NOLINT(google-explicit-constructor)
  const sens::SensitivityBackend& operator*() const { return *m_b; }
  const sens::SensitivityBackend* operator->() const { return m_b.get(); }

 private:
  std::unique_ptr<sens::SensitivityBackend> m_b;
};

}  // namespace sens_test
