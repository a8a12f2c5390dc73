# Wheels and the sdist of the Python package, from `maturin generate-ci github` (maturin 1.16.0),
# fitted to omnismc: one abi3 wheel per platform (pyo3's abi3-py39: CPython 3.9 and every later
# one), so no interpreter matrix and no free-threaded build (abi3 has none); each wheel, built on a
# runner of its platform, is installed where no Rust is on PATH and runs `python -m omnismc paper`
# (.ci/wheel-without-rust.sh). Built on every
# `v*` tag and by hand (workflow_dispatch: the files are the run's artifacts); published on tags
# only: a GitHub release with the wheels and the sdist, and PyPI only when the repository's
# variable PUBLISH_PYPI is "true" (omnismc is not on PyPI yet; trusted publishing, no token).
# tests/python/test_release_workflow.py checks these promises.
name: Release

on:
  push:
    tags:
      - "v*"
  workflow_dispatch:

permissions:
  contents: read

jobs:
  linux:
    runs-on: ${{ matrix.platform.runner }}
    strategy:
      matrix:
        platform:
          - runner: ubuntu-22.04
            target: x86_64
          - runner: ubuntu-22.04-arm
            target: aarch64
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.9"
      - name: Build wheels
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.platform.target }}
          args: --release --out dist
          sccache: ${{ !startsWith(github.ref, 'refs/tags/') }}
          manylinux: auto
      - name: Install the wheel without Rust and run the paper command
        shell: bash
        run: .ci/wheel-without-rust.sh dist
      - name: Upload wheels
        uses: actions/upload-artifact@v6
        with:
          name: wheels-linux-${{ matrix.platform.target }}
          path: dist

  windows:
    runs-on: ${{ matrix.platform.runner }}
    strategy:
      matrix:
        platform:
          - runner: windows-latest
            target: x64
            python_arch: x64
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.13"
          architecture: ${{ matrix.platform.python_arch }}
      - name: Build wheels
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.platform.target }}
          args: --release --out dist
          sccache: ${{ !startsWith(github.ref, 'refs/tags/') }}
      - name: Install the wheel without Rust and run the paper command
        shell: bash
        run: .ci/wheel-without-rust.sh dist
      - name: Upload wheels
        uses: actions/upload-artifact@v6
        with:
          name: wheels-windows-${{ matrix.platform.target }}
          path: dist

  macos:
    runs-on: ${{ matrix.platform.runner }}
    strategy:
      matrix:
        platform:
          - runner: macos-15-intel
            target: x86_64
          - runner: macos-latest
            target: aarch64
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.9"
      - name: Build wheels
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.platform.target }}
          args: --release --out dist
          sccache: ${{ !startsWith(github.ref, 'refs/tags/') }}
      - name: Install the wheel without Rust and run the paper command
        shell: bash
        run: .ci/wheel-without-rust.sh dist
      - name: Upload wheels
        uses: actions/upload-artifact@v6
        with:
          name: wheels-macos-${{ matrix.platform.target }}
          path: dist

  sdist:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v6
      - name: Build sdist
        uses: PyO3/maturin-action@v1
        with:
          command: sdist
          args: --out dist
      - name: Upload sdist
        uses: actions/upload-artifact@v6
        with:
          name: wheels-sdist
          path: dist

  release:
    name: Release
    runs-on: ubuntu-latest
    if: ${{ startsWith(github.ref, 'refs/tags/') }}
    needs: [linux, windows, macos, sdist]
    permissions:
      # Trusted publishing on PyPI and the artifact attestation
      id-token: write
      # The GitHub release and its files
      contents: write
      attestations: write
    steps:
      - uses: actions/download-artifact@v7
      - name: Generate artifact attestation
        uses: actions/attest@v4
        with:
          subject-path: 'wheels-*/*'
      - name: GitHub release with the wheels and the sdist
        env:
          GH_TOKEN: ${{ github.token }}
        run: gh release create "$GITHUB_REF_NAME" --repo "$GITHUB_REPOSITORY" --title "omnismc $GITHUB_REF_NAME" --generate-notes wheels-*/*
      - name: Install uv
        if: ${{ vars.PUBLISH_PYPI == 'true' }}
        uses: astral-sh/setup-uv@v7
      - name: Publish to PyPI (trusted publishing)
        if: ${{ vars.PUBLISH_PYPI == 'true' }}
        run: uv publish --trusted-publishing always 'wheels-*/*'
