// The data lines of a CSV file (a trace, an FRF) as a table of doubles, read in compiled
// code: the readers' fast path for files of millions of lines. It takes only what it can
// read exactly as the Python readers' line-by-line path would (plain decimal numbers, see
// below), and says "not plain" for anything else; that path then reads the file and names
// its fault. Both round decimal text correctly (std::from_chars, float()), so the two give
// the same table, bit for bit.
//
// A data line is ncol fields separated by commas, each a number with spaces or tabs around
// it: [+-] (digits [. [digits]] | . digits) [(e|E) [+-] digits]. Lines end at LF, CR or
// CRLF; blank lines (spaces and tabs only) and comments (first other character '#') are
// left out. Any other byte (a letter, non-ASCII, a control character), another field count,
// a number out of the range of a double: "not plain".
//
// The file is read in blocks (a few MiB whatever its size), twice: once to count its line
// ends (fast: the caller allocates the table once, with room for every line), once to fill.
#include "common.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>
#include <vector>

namespace snapff_binding {

namespace {

// Lines of a file from a byte offset, in blocks: next() gives each line without its end.
class Lines {
  public:
    Lines(const char *path, long long offset) : f_(std::fopen(path, "rb")) {
        if (f_ != nullptr && offset > 0 && std::fseek(f_, static_cast<long>(offset), SEEK_SET) != 0) {
            std::fclose(f_);
            f_ = nullptr;
        }
    }
    ~Lines() {
        if (f_ != nullptr) std::fclose(f_);
    }
    Lines(const Lines &) = delete;
    Lines &operator=(const Lines &) = delete;
    bool ok() const { return f_ != nullptr; }

    // The next line in [*begin, *end); false at the end of the file.
    bool next(const char **begin, const char **end) {
        for (;;) {
            const char *p = buf_.data() + pos_, *stop = buf_.data() + len_;
            const char *q;
            if (has_cr_) {
                q = p;
                while (q < stop && *q != '\n' && *q != '\r') ++q;
            } else {  // no CR in the buffer: the C library's vectorised scan
                q = static_cast<const char *>(std::memchr(p, '\n', static_cast<size_t>(stop - p)));
                if (q == nullptr) q = stop;
            }
            if (q < stop || (eof_ && p < stop)) {
                *begin = p;
                *end = q;
                size_t after = static_cast<size_t>(q - buf_.data());
                if (q < stop) after += 1;  // CR, LF; a CR then LF gives an empty line: left out
                pos_ = after;
                return true;
            }
            if (eof_) return false;
            refill();
        }
    }

  private:
    void refill() {
        std::memmove(buf_.data(), buf_.data() + pos_, len_ - pos_);  // the unfinished line
        len_ -= pos_;
        pos_ = 0;
        if (buf_.size() - len_ < kBlock) buf_.resize(len_ + kBlock);  // a line longer than a block
        const size_t got = std::fread(buf_.data() + len_, 1, buf_.size() - len_, f_);
        len_ += got;
        if (got == 0) eof_ = true;
        has_cr_ = std::memchr(buf_.data(), '\r', len_) != nullptr;
    }

    static constexpr size_t kBlock = size_t(1) << 22;
    std::FILE *f_;
    std::vector<char> buf_ = std::vector<char>(kBlock);
    size_t pos_ = 0, len_ = 0;
    bool eof_ = false, has_cr_ = false;
};

bool blank(char c) { return c == ' ' || c == '\t'; }
bool digit(char c) { return c >= '0' && c <= '9'; }

enum class Line { skip, data, bad };

// Check one line and convert its ncol numbers into out[0], out[stride], ... (a column each).
// std::from_chars reads the grammar above once its first character is a digit or a point
// (after the sign: it takes '-' but no '+', and never "inf" or "nan" then).
Line parse_line(const char *p, const char *end, size_t ncol, double *out, size_t stride) {
    for (size_t j = 0; j < ncol; ++j) {
        while (p < end && blank(*p)) ++p;
        const bool plus = p < end && *p == '+';
        if (plus) ++p;
        const char *first = !plus && p < end && *p == '-' ? p + 1 : p;
        if (first == end || !(digit(*first) || *first == '.')) return Line::bad;
        const auto r = std::from_chars(p, end, out[j * stride]);
        if (r.ec != std::errc()) return Line::bad;  // no digits, or out of the range of a double
        p = r.ptr;
        while (p < end && blank(*p)) ++p;
        if (j + 1 < ncol) {
            if (p == end || *p != ',') return Line::bad;
            ++p;
        }
    }
    return p == end ? Line::data : Line::bad;
}

// How often c occurs in p[0, n): memchr is the C library's vectorised scan.
long long count(const char *p, size_t n, char c) {
    long long k = 0;
    const char *end = p + n;
    while ((p = static_cast<const char *>(std::memchr(p, c, static_cast<size_t>(end - p)))) != nullptr) {
        ++k;
        ++p;
    }
    return k;
}

// At least as many lines as the file has from offset (LF or CR line ends, counted as fast as
// the file is read), so that the caller allocates the table once; -1 if the file
// cannot be read (the Python path says why).
long long table_rows(const nb::bytes &path, long long offset) {
    nb::gil_scoped_release nogil;
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (f == nullptr) return -1;
    if (offset > 0 && std::fseek(f, static_cast<long>(offset), SEEK_SET) != 0) {
        std::fclose(f);
        return -1;
    }
    std::vector<char> buf(size_t(1) << 22);
    long long lf = 0, cr = 0;
    size_t got;
    while ((got = std::fread(buf.data(), 1, buf.size(), f)) > 0) {
        lf += count(buf.data(), got, '\n');
        cr += count(buf.data(), got, '\r');
    }
    std::fclose(f);
    return (lf > cr ? lf : cr) + 1;  // CRLF: both count the line once
}

// Fill the first columns of out (ncol, rows: one row of out per column of the file, so that
// each is contiguous) with the data lines from offset, each ncol plain numbers; the lines
// filled, or -1: not plain, more lines than out has room for, or unreadable.
long long table_fill(const nb::bytes &path, long long offset,
                     nb::ndarray<double, nb::ndim<2>, nb::c_contig, nb::device::cpu> out) {
    const size_t ncol = out.shape(0), rows = out.shape(1);
    double *col = out.data();
    nb::gil_scoped_release nogil;
    Lines lines(path.c_str(), offset);
    if (!lines.ok() || ncol == 0) return -1;
    const char *b, *e;
    size_t k = 0;
    while (lines.next(&b, &e)) {
        const char *q = b;
        while (q < e && blank(*q)) ++q;
        if (q == e || *q == '#') continue;
        if (k == rows || parse_line(b, e, ncol, col + k, rows) != Line::data) return -1;
        ++k;
    }
    return static_cast<long long>(k);
}

}  // namespace

void register_table(nb::module_ &m) {
    m.def("table_rows", &table_rows, nb::arg("path"), nb::arg("offset"),
          "At least the lines of a file from a byte offset, or -1 (see bindings/table.cpp).");
    m.def("table_fill", &table_fill, nb::arg("path"), nb::arg("offset"), nb::arg("out"),
          "Fill out (ncol, rows) with the data lines of plain numbers: the lines filled, or -1.");
}

}  // namespace snapff_binding
