#pragma once
// Rows of an option table. Each row owns one option's name, default, help text and check: it
// declares the option to Boost.Program_options and reads its value back typed and checked, so
// no default or list of allowed values is written twice.
#include <chrono>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsr/cli/options.hpp"

namespace dsr::cli {

/// `read()`, a row reading its value; a rejection (std::invalid_argument) of a value that a --config
/// file gave starts with that file and line.
template <typename Read>
auto ReadAt(const CommandLine& cli, const char* name, const Read& read) -> decltype(read()) {
  try {
    return read();
  } catch (const std::invalid_argument& e) {
    const std::string origin = cli.OriginOf(name);
    if (origin.empty()) throw;
    throw std::invalid_argument(origin + e.what());
  }
}

/// An option whose value is one of a few words, each standing for a value of the enum `E`.
template <typename E>
struct Choice {
  struct Word {
    const char* word;
    E value;
  };
  const char* name;
  E fallback;  ///< the default
  std::vector<Word> words;
  const char* help;

  void Declare(po::options_description& into) const {
    into.add_options()(name, po::value<std::string>()->default_value(WordOf(fallback)), help);
  }
  /// The value `word` stands for; else "--name: expected a, b or c, got 'word'".
  E Parse(const std::string& word) const {
    for (const Word& w : words)
      if (word == w.word) return w.value;
    std::string expected;
    for (size_t i = 0; i < words.size(); ++i)
      expected += std::string(i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i].word;
    throw std::invalid_argument("--" + std::string(name) + ": expected " + expected + ", got '" + word + "'");
  }
  E From(const CommandLine& cli) const {
    return ReadAt(cli, name, [&] { return Parse(cli.get<std::string>(name)); });
  }
  /// The word of `value`, as the command line spells it.
  std::string WordOf(E value) const {
    for (const Word& w : words)
      if (w.value == value) return w.word;
    throw std::logic_error("--" + std::string(name) + ": a value without a word");
  }
};

/// A number, with an optional check.
template <typename T>
struct Number {
  const char* name;
  T fallback;
  const char* help;
  /// "" when the value is allowed, else what follows "--name: " in the error. Empty: any value.
  std::function<std::string(T)> check;

  void Declare(po::options_description& into) const {
    into.add_options()(name, po::value<T>()->default_value(fallback), help);
  }
  T From(const CommandLine& cli) const {
    return ReadAt(cli, name, [&] {
      const T value = cli.get<T>(name);
      const std::string why = check ? check(value) : "";
      if (!why.empty()) throw std::invalid_argument("--" + std::string(name) + ": " + why);
      return value;
    });
  }
};

/// A real number whose default --help shows as written (`shown`, e.g. "0.95"), not as Boost
/// prints the double nearest it.
struct Real {
  const char* name;
  double fallback;
  const char* shown;
  const char* help;

  void Declare(po::options_description& into) const {
    into.add_options()(name, po::value<double>()->default_value(fallback, shown), help);
  }
  double From(const CommandLine& cli) const { return cli.get<double>(name); }
};

/// A value without a default: none unless given.
template <typename T>
struct Maybe {
  const char* name;
  const char* help;

  void Declare(po::options_description& into) const { into.add_options()(name, po::value<T>(), help); }
  std::optional<T> From(const CommandLine& cli) const {
    if (!cli.has(name)) return std::nullopt;
    return cli.get<T>(name);
  }
};

/// Texts, one per time the option is given (or, `multitoken`, the words after it); none unless
/// given.
struct Words {
  const char* name;
  bool multitoken;
  const char* help;

  void Declare(po::options_description& into) const {
    auto* value = po::value<std::vector<std::string>>();
    if (multitoken) value->multitoken();
    into.add_options()(name, value, help);
  }
  std::vector<std::string> From(const CommandLine& cli) const {
    return cli.has(name) ? cli.get<std::vector<std::string>>(name) : std::vector<std::string>{};
  }
};

/// A check for Number<int>: "expected LOW..HIGH", with ", got VALUE" if `say_value`.
inline std::function<std::string(int)> InRange(int low, int high, bool say_value = true) {
  return [=](int value) {
    if (value >= low && value <= high) return std::string();
    return "expected " + std::to_string(low) + ".." + std::to_string(high) +
           (say_value ? ", got " + std::to_string(value) : "");
  };
}

/// A duration in seconds, in (0, 86400].
struct Seconds {
  const char* name;
  double fallback;
  const char* help;

  void Declare(po::options_description& into) const {
    into.add_options()(name, po::value<double>()->default_value(fallback), help);
  }
  /// Whole milliseconds; else "--name: must be in (0, 86400] seconds".
  std::chrono::milliseconds From(const CommandLine& cli) const {
    return ReadAt(cli, name, [&] {
      const double s = cli.get<double>(name);
      if (!(s > 0.0) || s > 86400.0)
        throw std::invalid_argument("--" + std::string(name) + ": must be in (0, 86400] seconds");
      return std::chrono::milliseconds(static_cast<long long>(s * 1000.0));
    });
  }
};

/// A switch: false unless given.
struct Flag {
  const char* name;
  const char* help;

  void Declare(po::options_description& into) const { into.add_options()(name, po::bool_switch(), help); }
  bool From(const CommandLine& cli) const { return cli.get<bool>(name); }
};

/// Free text, with a default or none (then "" when not given).
struct Text {
  const char* name;
  std::optional<std::string> fallback;
  const char* help;

  void Declare(po::options_description& into) const {
    auto* value = po::value<std::string>();
    if (fallback) value->default_value(*fallback);
    into.add_options()(name, value, help);
  }
  std::string From(const CommandLine& cli) const { return cli.has(name) ? cli.get<std::string>(name) : ""; }
};

}  // namespace dsr::cli
