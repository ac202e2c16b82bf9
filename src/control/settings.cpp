#include <sdre/control/settings.hpp>

#include <stdexcept>

namespace sdre {

void SettingsTable::FailOption(const OptionError& e) const {
  const bool here = !e.key.empty() && Has(e.key);
  if (here && e.index) FailAt(e.key, *e.index, e.Message());
  Fail(here ? e.key : std::string(), e.Message());
  // Fail() is [[noreturn]]; gcc -O1 cannot see that through the virtual call and warns.
  throw std::logic_error("SettingsTable::Fail returned");
}

}  // namespace sdre
