#pragma once
// A small declarative command-line parser: each command declares its positionals, options and
// flags with a help line; --help prints them; anything unknown or malformed is a UsageError
// naming the option.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hexshape::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Arguments {
 public:
  Arguments(std::string command, std::string synopsis, std::string description);

  void positional(std::string name, std::string help, std::string* target, bool required = true);
  void flag(std::string name, std::string help, bool* target);
  void option(std::string name, std::string metavar, std::string help, std::function<void(const std::string&)> set);
  void option(std::string name, std::string metavar, std::string help, std::string* target);
  void option(std::string name, std::string metavar, std::string help, double* target);
  void option(std::string name, std::string metavar, std::string help, int* target);

  // Returns false when --help was asked for (the help is printed to stdout).
  bool parse(const std::vector<std::string>& args);
  std::string help() const;
  bool given(const std::string& name) const;

 private:
  struct Option {
    std::string name, metavar, help;
    std::function<void(const std::string&)> set;
    bool is_flag = false;
    bool seen = false;
  };
  struct Positional {
    std::string name, help;
    std::string* target;
    bool required;
  };
  std::string command_, synopsis_, description_;
  std::vector<Option> options_;
  std::vector<Positional> positionals_;
};

double parse_double(const std::string& option, const std::string& text);
int parse_int(const std::string& option, const std::string& text);
// "10" -> {10, 10, 10}; "10,12,8" -> {10, 12, 8} (count values expected).
std::vector<int> parse_int_list(const std::string& option, const std::string& text, int count);
std::vector<double> parse_double_list(const std::string& option, const std::string& text, int count);

}  // namespace hexshape::cli
