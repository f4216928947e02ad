// The worst case of a convergence grid (a solve against its tight reference over many
// inputs): the largest error with where it occurred, and the largest energy balance error,
// for the summary line such a test prints.
#pragma once

#include <algorithm>
#include <string>

namespace soilpen::test {

struct GridWorst {
  double error = 0;
  double balance = 0;
  std::string where;

  void note(double case_error, double balance_error, const std::string& case_name) {
    if (case_error > error) {
      error = case_error;
      where = case_name;
    }
    balance = std::max(balance, balance_error);
  }
};

}  // namespace soilpen::test
