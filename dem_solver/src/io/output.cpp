// TimeSeries and the energy columns (output.hpp); the snapshots are in
// snapshot_writer.cpp.
#include "fdcosim/dem/io/output.hpp"

#include "fdcosim/dem/io/hdf5_file.hpp"

#include <iomanip>
#include <stdexcept>

namespace fdcosim::dem {

TimeSeries::TimeSeries(const std::filesystem::path& csv_path, const std::filesystem::path& h5_path,
                       std::vector<std::string> columns)
    : h5_path_(h5_path), columns_(std::move(columns)), data_(columns_.size()), csv_(csv_path) {
  if (!csv_) throw std::runtime_error(csv_path.string() + ": cannot write");
  csv_ << std::setprecision(12);
  for (std::size_t k = 0; k < columns_.size(); ++k) csv_ << (k ? "," : "") << columns_[k];
  csv_ << '\n' << std::flush;
}

TimeSeries::~TimeSeries() {
  try {
    close();
  } catch (...) {
    // the CSV holds every row already
  }
}

void TimeSeries::record(const std::vector<double>& row) {
  if (row.size() != columns_.size()) {
    throw std::invalid_argument("time series: row of " + std::to_string(row.size()) + " values for " +
                                std::to_string(columns_.size()) + " columns");
  }
  for (std::size_t k = 0; k < row.size(); ++k) {
    data_[k].push_back(row[k]);
    csv_ << (k ? "," : "") << row[k];
  }
  csv_ << '\n' << std::flush;
  ++n_rows_;
}

void TimeSeries::restore_rows(const std::vector<std::vector<double>>& columns) {
  if (n_rows_ != 0) throw std::logic_error("TimeSeries::restore_rows on a series with rows");
  if (columns.size() != columns_.size()) {
    throw std::invalid_argument("time series: " + std::to_string(columns.size()) + " columns to restore for " +
                                std::to_string(columns_.size()));
  }
  const std::size_t n = columns.empty() ? 0 : columns.front().size();
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (columns[k].size() != n) {
      throw std::invalid_argument("time series: column " + columns_[k] + " has " +
                                  std::to_string(columns[k].size()) + " rows to restore, column " + columns_[0] +
                                  " " + std::to_string(n));
    }
  }
  std::vector<double> row(columns.size());
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t k = 0; k < columns.size(); ++k) row[k] = columns[k][r];
    record(row);
  }
}

std::uint64_t TimeSeries::csv_bytes() { return std::uint64_t(csv_.tellp()); }

void TimeSeries::close() {
  if (closed_) return;
  closed_ = true;
  Hdf5File file(h5_path_, Hdf5File::Mode::create);
  file.ensure_group("/series");
  for (std::size_t k = 0; k < columns_.size(); ++k) file.write("/series/" + columns_[k], data_[k]);
}

std::vector<std::string> energy_columns() {
  return {"kinetic", "elastic", "friction_dissipated", "rolling_dissipated", "damping_dissipated",
          "gravity_work", "boundary_work", "balance_error"};
}

std::vector<double> energy_row(const Simulation& simulation) {
  const EnergyLedger& e = simulation.energy();
  return {e.kinetic(), e.elastic(), e.friction_dissipated, e.rolling_dissipated, e.damping_dissipated,
          e.gravity_work, e.boundary_work, e.balance_error()};
}

}  // namespace fdcosim::dem
