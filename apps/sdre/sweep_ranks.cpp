#include "sweep_ranks.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#ifdef SDRE_HAVE_MPI
#include <mpi.h>
#endif

namespace sdre::cli {
namespace {

bool EnvInt(const char* name, int* value) {
  const char* text = std::getenv(name);
  if (text == nullptr || *text == '\0') return false;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (*end != '\0' || v < 0 || v > 1000000) return false;
  *value = static_cast<int>(v);
  return true;
}

#ifdef SDRE_HAVE_MPI
/// A rank's rows as CBOR (doubles exact, so rank 0 writes the same digits as a single process).
std::vector<std::uint8_t> Pack(const SweepResult& r) {
  nlohmann::json rows = nlohmann::json::array();
  const std::size_t nc = r.controllers.size();
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    if (nc == 0 || r.rows[p * nc].status.empty()) continue;
    nlohmann::json point = {{"p", p}, {"v", r.points[p]}};
    nlohmann::json cs = nlohmann::json::array();
    for (std::size_t c = 0; c < nc; ++c) {
      const SweepRow& row = r.rows[p * nc + c];
      cs.push_back({row.status, row.outcome, row.cause, row.cost_trapz, row.cost, row.t_end, row.x_end_norm,
                    row.rhs_evaluations, row.accepted_steps, row.rejected_steps, row.gain_updates, row.time_s,
                    row.message, row.cost_status});
    }
    point["r"] = std::move(cs);
    rows.push_back(std::move(point));
  }
  return nlohmann::json::to_cbor(nlohmann::json{{"rows", rows}, {"not_run", r.not_run}});
}

void Unpack(const std::uint8_t* data, std::size_t size, SweepResult& r) {
  const nlohmann::json j = nlohmann::json::from_cbor(data, data + size);
  const std::size_t nc = r.controllers.size();
  r.not_run += j.at("not_run").get<std::size_t>();
  for (const nlohmann::json& point : j.at("rows")) {
    const std::size_t p = point.at("p").get<std::size_t>();
    r.points.at(p) = point.at("v").get<std::vector<double>>();
    const nlohmann::json& cs = point.at("r");
    for (std::size_t c = 0; c < nc; ++c) {
      SweepRow& row = r.rows.at(p * nc + c);
      const nlohmann::json& x = cs.at(c);
      row.point = p;
      row.controller = r.controllers[c];
      row.status = x.at(0).get<std::string>();
      row.outcome = x.at(1).get<std::string>();
      row.cause = x.at(2).get<std::string>();
      const auto number = [](const nlohmann::json& v) {
        return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
      };
      row.cost_trapz = number(x.at(3));
      row.cost = number(x.at(4));
      row.t_end = number(x.at(5));
      row.x_end_norm = number(x.at(6));
      row.rhs_evaluations = x.at(7).get<long>();
      row.accepted_steps = x.at(8).get<long>();
      row.rejected_steps = x.at(9).get<long>();
      row.gain_updates = x.at(10).get<long>();
      row.time_s = number(x.at(11));
      row.message = x.at(12).get<std::string>();
      row.cost_status = x.at(13).get<std::string>();
    }
  }
}
#endif

}  // namespace

void SweepRanks::FromEnvironment(int* rank, int* size, bool* launched) {
  *rank = 0;
  *size = 1;
  *launched = false;
  int v = 0;
  if (EnvInt("OMPI_COMM_WORLD_SIZE", &v) || EnvInt("PMI_SIZE", &v)) {
    *launched = true;
    *size = v;
  }
  if (EnvInt("OMPI_COMM_WORLD_RANK", &v) || EnvInt("PMI_RANK", &v) || EnvInt("PMIX_RANK", &v)) {
    *launched = true;
    *rank = v;
  }
}

SweepRanks::SweepRanks() {
  bool launched = false;
  FromEnvironment(&rank_, &size_, &launched);
#ifdef SDRE_HAVE_MPI
  if (launched) {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) MPI_Init(nullptr, nullptr);
    mpi_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
#else
  if (launched && size_ > 1)
    throw SweepError("sdre sweep: started by an MPI launcher with " + std::to_string(size_) +
                     " ranks, but this sdre was built without MPI (install libopenmpi-dev and configure with "
                     "-DSDRE_WITH_MPI=ON), so every rank would run every point: run it without mpirun");
#endif
}

SweepRanks::~SweepRanks() {
#ifdef SDRE_HAVE_MPI
  if (mpi_) {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
#endif
}

bool SweepRanks::AllOk(bool ok) const {
#ifdef SDRE_HAVE_MPI
  if (mpi_ && size_ > 1) {
    int mine = ok ? 1 : 0, all = 0;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    return all == 1;
  }
#endif
  return ok;
}

void SweepRanks::Gather(SweepResult& result) const {
#ifdef SDRE_HAVE_MPI
  if (!mpi_ || size_ <= 1) return;
  const std::vector<std::uint8_t> mine = Pack(result);
  int bytes = static_cast<int>(mine.size());
  std::vector<int> sizes(static_cast<std::size_t>(size_), 0), offsets(static_cast<std::size_t>(size_), 0);
  MPI_Gather(&bytes, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<std::uint8_t> all;
  if (rank_ == 0) {
    long long total = 0;
    for (int k = 0; k < size_; ++k) {
      offsets[static_cast<std::size_t>(k)] = static_cast<int>(total);
      total += sizes[static_cast<std::size_t>(k)];
    }
    all.resize(static_cast<std::size_t>(total));
  }
  MPI_Gatherv(mine.data(), bytes, MPI_BYTE, all.data(), sizes.data(), offsets.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
  if (rank_ != 0) return;
  result.not_run = 0;
  for (int k = 0; k < size_; ++k)
    Unpack(all.data() + offsets[static_cast<std::size_t>(k)], static_cast<std::size_t>(sizes[static_cast<std::size_t>(k)]),
           result);
#else
  (void)result;
#endif
}

}  // namespace sdre::cli
