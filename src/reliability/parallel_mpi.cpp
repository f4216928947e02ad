// The MPI evaluator (reliability.hpp): each batch split into contiguous index ranges, one
// per rank, evaluated by the rank's threads, and gathered on every rank in index order, so
// that every rank runs the method's (deterministic) logic on the same numbers and rank 0
// reports. Compiled to stubs that refuse when the build has no MPI (-DSOILPEN_WITH_MPI=OFF).
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "soilpen/reliability/reliability.hpp"

#ifdef SOILPEN_WITH_MPI
#include <mpi.h>
#endif

namespace soilpen {

#ifdef SOILPEN_WITH_MPI

namespace {

class MpiEvaluator : public Evaluator {
 public:
  explicit MpiEvaluator(int threads) : local_(threads) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int threads() const override { return local_.threads(); }
  int ranks() const override { return size_; }
  bool is_root() const override { return rank_ == 0; }

  std::vector<Evaluation> evaluate(std::uint64_t count, int dimension, const PointFunction& point,
                                   const LimitStateFunction& g) const override {
    auto first_of = [&](int r) { return count * static_cast<std::uint64_t>(r) / size_; };
    const std::uint64_t begin = first_of(rank_), end = first_of(rank_ + 1);
    std::vector<Evaluation> local;
    try {
      local = local_.evaluate(
          end - begin, dimension,
          [&](std::uint64_t i, std::span<double> u) { point(begin + i, u); }, g);
    } catch (const std::exception& e) {
      // Another rank cannot know: stop the job rather than hang in the gather below.
      std::fprintf(stderr, "soilpen: error (rank %d): %s\n", rank_, e.what());
      MPI_Abort(MPI_COMM_WORLD, 1);
    }
    // Values: every rank's block, gathered in rank order = index order.
    std::vector<int> counts(size_), displs(size_);
    for (int r = 0; r < size_; ++r) {
      counts[r] = static_cast<int>(first_of(r + 1) - first_of(r));
      displs[r] = static_cast<int>(first_of(r));
    }
    std::vector<double> mine(local.size()), all(count);
    for (std::size_t i = 0; i < local.size(); ++i) mine[i] = local[i].g;
    MPI_Allgatherv(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(),
                   counts.data(), displs.data(), MPI_DOUBLE, MPI_COMM_WORLD);
    // Failure messages: "index\tmessage\n" records, gathered as text.
    std::string text;
    for (std::size_t i = 0; i < local.size(); ++i) {
      if (local[i].ok()) continue;
      std::string msg = local[i].error;
      for (char& c : msg)
        if (c == '\n' || c == '\t') c = ' ';
      text += std::to_string(begin + i) + '\t' + msg + '\n';
    }
    int length = static_cast<int>(text.size());
    std::vector<int> lengths(size_), offsets(size_);
    MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
    int total = 0;
    for (int r = 0; r < size_; ++r) offsets[r] = total, total += lengths[r];
    std::string gathered(static_cast<std::size_t>(total), '\0');
    MPI_Allgatherv(text.data(), length, MPI_CHAR, gathered.data(), lengths.data(), offsets.data(),
                   MPI_CHAR, MPI_COMM_WORLD);
    std::vector<Evaluation> out(count);
    for (std::uint64_t i = 0; i < count; ++i) out[i].g = all[i];
    std::size_t pos = 0;
    while (pos < gathered.size()) {
      const std::size_t tab = gathered.find('\t', pos), eol = gathered.find('\n', pos);
      const std::uint64_t index = std::stoull(gathered.substr(pos, tab - pos));
      out[index].error = gathered.substr(tab + 1, eol - tab - 1);
      pos = eol + 1;
    }
    return out;
  }

 private:
  ThreadEvaluator local_;
  int rank_ = 0, size_ = 1;
};

}  // namespace

bool mpi_available() {
  return true;
}

std::unique_ptr<Evaluator> make_mpi_evaluator(int threads) {
  return std::make_unique<MpiEvaluator>(threads);
}

MpiSession::MpiSession(int* argc, char*** argv) {
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    MPI_Init(argc, argv);
    active_ = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (active_) MPI_Finalize();
}

#else

bool mpi_available() {
  return false;
}

std::unique_ptr<Evaluator> make_mpi_evaluator(int) {
  throw std::invalid_argument("this soilpen was built without MPI (-DSOILPEN_WITH_MPI=ON)");
}

MpiSession::MpiSession(int*, char***) {}
MpiSession::~MpiSession() = default;

#endif

}  // namespace soilpen
