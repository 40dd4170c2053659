# `fdd info DIR --card`: what a dataset's card states that the runs themselves do not.
license: https://creativecommons.org/licenses/by/4.0/   # CC BY 4.0 for data fdd simulates; the owner of a dataset may choose another (--license)
