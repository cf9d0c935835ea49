// The part of d3-contour's API the dashboard uses (the package ships no types of its own).
declare module "d3-contour" {
  export interface ContourMultiPolygon {
    type: "MultiPolygon";
    value: number;
    coordinates: number[][][][];
  }
  export interface Contours {
    (values: ArrayLike<number>): ContourMultiPolygon[];
    size(size: [number, number]): Contours;
    thresholds(thresholds: number | number[]): Contours;
    smooth(smooth: boolean): Contours;
  }
  export function contours(): Contours;
}

// d3-scale-chromatic's viridis ramp (one of its source modules, with no imports of its own).
declare module "d3-scale-chromatic/viridis" {
  const viridis: (t: number) => string;
  export default viridis;
}
