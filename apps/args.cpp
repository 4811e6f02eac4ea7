#include "args.hpp"

#include <optional>

#include "error.hpp"

namespace stride::cli {

Arguments parse_arguments(const std::vector<std::string>& args, std::string_view command,
                          std::initializer_list<std::string_view> allowed) {
  Arguments out;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      out.help = true;
      continue;
    }
    if (a.size() < 2 || a[0] != '-') {
      out.positional.push_back(a);
      continue;
    }
    std::string name = a;
    std::optional<std::string> value;
    if (const auto eq = a.find('='); eq != std::string::npos) {
      name = a.substr(0, eq);
      value = a.substr(eq + 1);
    }
    bool known = false;
    for (const std::string_view k : allowed) known = known || name == k;
    if (!known) {
      throw InputError("unknown option '" + one_line(name) + "' for 'stride " + std::string(command) +
                       "' (see stride " + std::string(command) + " --help)");
    }
    if (!value) {
      if (i + 1 >= args.size()) throw InputError("option " + name + " needs a value");
      value = args[++i];
    }
    if (value->empty()) throw InputError("option " + name + " needs a non-empty value");
    if (out.options.contains(name)) throw InputError("option " + name + " given twice");
    out.options[name] = *value;
  }
  return out;
}

}  // namespace stride::cli
