/* Runs a fuzz target's LLVMFuzzerTestOneInput on the files named on its command line, once
 * each: the CTest replay of the seed corpora and of the findings' reproducers, built with
 * any C compiler (and its sanitizers where it has them), no libFuzzer needed.
 * Exit 0 when every input ran; a broken invariant aborts (as under libFuzzer). */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_INPUT (1u << 20)

int main(int argc, char **argv)
{
    static uint8_t buf[MAX_INPUT];
    int i, ran = 0;
    for (i = 1; i < argc; ++i) {
        FILE *f = fopen(argv[i], "rb");
        size_t n;
        if (f == NULL) {
            fprintf(stderr, "%s: cannot open\n", argv[i]);
            return 2;
        }
        n = fread(buf, 1, MAX_INPUT, f);
        fclose(f);
        (void)LLVMFuzzerTestOneInput(buf, n);
        ++ran;
    }
    printf("%d inputs replayed\n", ran);
    return ran > 0 ? 0 : 1;
}
