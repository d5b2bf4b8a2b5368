// Host side of the processor-in-the-loop transport test: the same kernel as semihosting-echo.elf
// (pil_kernel.cpp), compiled by the host compiler, on the same input file. The file is read and
// written in one piece, so that an instruction count of this program is the kernel's.
//   pil-reference IN OUT
#include <cstdio>
#include <vector>

#include "pil_kernel.hpp"

int main(int argc, char** argv) {
  using visforce::pil::kInputsPerRecord;
  using visforce::pil::kOutputsPerRecord;
  if (argc != 3) {
    std::fprintf(stderr, "usage: pil-reference IN OUT\n");
    return 2;
  }
  std::FILE* in = std::fopen(argv[1], "rb");
  if (in == nullptr) {
    std::fprintf(stderr, "pil-reference: cannot open %s\n", argv[1]);
    return 1;
  }
  std::vector<double> input;
  double chunk[1024];
  for (std::size_t n; (n = std::fread(chunk, sizeof(double), 1024, in)) > 0;) input.insert(input.end(), chunk, chunk + n);
  std::fclose(in);
  const std::size_t records = input.size() / kInputsPerRecord;
  std::vector<double> output(records * kOutputsPerRecord);
  visforce::pil::ForceKernel kernel;
  for (std::size_t k = 0; k < records; ++k) kernel.step(&input[k * kInputsPerRecord], &output[k * kOutputsPerRecord]);
  std::FILE* out = std::fopen(argv[2], "wb");
  if (out == nullptr || std::fwrite(output.data(), sizeof(double), output.size(), out) != output.size()) {
    std::fprintf(stderr, "pil-reference: cannot write %s\n", argv[2]);
    return 1;
  }
  std::fclose(out);
  std::printf("pil-reference: %zu records\n", records);
  return 0;
}
